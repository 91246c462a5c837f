// Browser tests of `phalanx ui` (issue 13): Debian's chromium, headless,
// driven by puppeteer-core (pinned in tests/ui/package-lock.json), ONE
// browser process for every page, against `phalanx ui --bus sim` served by
// the dashboard's own process. Screenshots of each view go to OUT_DIR.
//   - the overview lists five fingers;
//   - a jog of the index flexion moves its plot and the finger arrives;
//   - a parameter edit shows its diff, commits, verifies and stores, and
//     `phalanx params get` in another process (booting from the flash file)
//     sees it;
//   - a refused value shows its reason and changes nothing;
//   - the stop button idles every finger;
//   - a page that goes away: its jogged finger is held, then idle;
//   - a viewer without the token is read-only;
//   - a bus that went away is said on a banner, which goes when it is back
//     (the page's side; the server's is in test_ui_core);
//   - the overview shows every finger's motor temperatures and its CAN
//     controller counters (read by SDO at a low rate): numbers, not '-';
//   - identification of one motor of one finger started from the page:
//     progress per phase while it runs, then the torque-velocity plot with
//     the thesis and Connette fits (IDENTIFY_FINGER / IDENTIFY_MOTOR);
//   - performance: requestAnimationFrame intervals above 1.5 frame periods
//     (dropped frames) and TPDO receive -> draw latency (median, p99) with
//     five fingers streaming, written to OUT_DIR/perf.json.
// Usage: node browser.mjs PHALANX OUT_DIR NODE_MODULES_DIR
// Exit 77 (ctest: skipped) when /usr/bin/chromium or puppeteer-core is missing.
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { startUi, check } from './ui_process.mjs';

const [phalanx, outDir, modulesDir] = process.argv.slice(2);
const CHROMIUM = '/usr/bin/chromium';
if (!fs.existsSync(CHROMIUM)) {
  console.log('SKIP: ' + CHROMIUM + ' is not installed (apt-get install chromium; toolchain/install-deps.sh)');
  process.exit(77);
}
let puppeteer;
try {
  const require = createRequire(path.join(modulesDir, 'package.json'));
  puppeteer = (await import(require.resolve('puppeteer-core'))).default;
} catch (e) {
  console.log('SKIP: puppeteer-core is not installed in ' + modulesDir + ' (npm ci from tests/ui/package-lock.json): ' + e.message);
  process.exit(77);
}

fs.mkdirSync(outDir, { recursive: true });
const failures = [];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const t0 = Date.now();
const HOLD_TIME_S = 0.5;  // UiParams::hold_time (default)
const IDENTIFY_FINGER = 'index';
const IDENTIFY_MOTOR = 1;  // the distal motor: one motor keeps the test short (duration in the log)

async function waitFor(page, fn, arg, timeout, what) {
  try {
    await page.waitForFunction(fn, { timeout, polling: 50 }, arg);
    return true;
  } catch (e) {
    console.log('  (timed out: ' + what + ')');
    return false;
  }
}
const shot = (page, name) => page.screenshot({ path: path.join(outDir, name + '.png'), fullPage: true });
const overviewOf = (page) => page.evaluate(() => window.__ui.overview && window.__ui.overview.fingers);

const ui = await startUi(phalanx, path.join(outDir, 'server'));
const browser = await puppeteer.launch({
  executablePath: CHROMIUM,
  headless: true,
  args: ['--headless=new', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-dev-shm-usage',
    '--no-first-run', '--disable-extensions', '--disable-sync', '--mute-audio', '--window-size=1280,1000'],
  defaultViewport: { width: 1280, height: 1000 },
});
try {
  const page = await browser.newPage();
  const consoleErrors = [];
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  await page.goto(ui.url, { waitUntil: 'load' });

  // ---- overview ----
  await waitFor(page, () => document.querySelectorAll('#overview tbody tr').length === 5 &&
    window.__ui.overview.fingers.every((f) => f.nmt === 'operational'), null, 10000, 'overview of five operational fingers');
  const rows = await page.$$eval('#overview tbody tr', (trs) => trs.map((tr) => tr.dataset.finger));
  check(JSON.stringify(rows) === JSON.stringify(['thumb', 'index', 'middle', 'ring', 'little']),
    'the overview lists five fingers: ' + rows.join(', '), failures);
  const access = await page.$eval('#access', (e) => e.textContent);
  check(access.startsWith('control'), 'the page with the token is in control (' + access + ')', failures);
  // Temperatures and CAN counters: one SDO read per 50 ms across the hand, a finger's ten in 0.5 s.
  const slow = await waitFor(page, () => window.__ui.overview.fingers.every((f) => f.temperature && f.can) &&
    document.querySelectorAll('#overview tbody tr[data-temperature][data-can]').length === 5, null, 10000,
    'temperatures and CAN counters of every finger');
  const slowRows = await page.$$eval('#overview tbody tr', (trs) => trs.map((tr) => ({
    finger: tr.dataset.finger, cells: [...tr.children].map((td) => td.textContent) })));
  const head = await page.$$eval('#overview thead th', (ths) => ths.map((th) => th.textContent));
  const col = (name) => head.indexOf(name);
  const shown = slowRows.map((r) => ({ finger: r.finger, temp: r.cells[col('motor temperatures')],
    can: r.cells[col('CAN TEC / REC')], counts: r.cells[col('bus-off / rx overruns / tx errors')] }));
  const numeric = shown.every((r) => /^-?\d+\.\d \/ -?\d+\.\d \/ -?\d+\.\d degC$/.test(r.temp) &&
    /^\d+ \/ \d+$/.test(r.can) && /^\d+ \/ \d+ \/ \d+$/.test(r.counts));
  const plausible = shown.every((r) => r.temp.split(' / ').every((t) => Number.parseFloat(t) > -40 && Number.parseFloat(t) < 150));
  check(slow && numeric && plausible, 'the overview shows temperatures and CAN counters as numbers: ' +
    shown.map((r) => r.finger + ' ' + r.temp + ', TEC/REC ' + r.can + ', ' + r.counts).join('; '), failures);
  await shot(page, '1_overview');

  // ---- jog of the index flexion ----
  await page.evaluate(() => window.__ui.showView('commands'));
  const flexBefore = await page.evaluate(() => { const r = window.__ui.rings[1]; return r.cols[2][r.last()]; });
  const target = 60.0;
  await page.evaluate((v) => {
    const s = document.getElementById('jog-index-flex');
    s.value = v;
    s.dispatchEvent(new Event('input'));
    s.dispatchEvent(new Event('change'));
  }, target);
  await sleep(200);
  await shot(page, '2_commands_jog');
  await page.evaluate(() => window.__ui.showView('plots'));
  const arrived = await waitFor(page, (v) => {
    const r = window.__ui.rings[1]; const k = r.last();
    return Math.abs(r.cols[2][k] - v) < 0.5 && Math.abs(r.cols[5][k] - v) < 1e-3;
  }, target, 5000, 'index flexion at the target');
  const flexAfter = await page.evaluate(() => { const r = window.__ui.rings[1]; return r.cols[2][r.last()]; });
  check(arrived, 'the index flexion arrives: ' + flexBefore.toFixed(2) + ' -> ' + flexAfter.toFixed(2) + ' deg (target ' + target + ', within 0.5)', failures);
  await sleep(300);
  // The plot moved: the drawn series of index flexion (uPlot's own data) spans the move.
  const drawn = await page.evaluate(() => {
    const d = window.__ui.plots[1].pos.data[3].filter((v) => v !== null);
    const ref = window.__ui.plots[1].pos.data[6].filter((v) => v !== null);
    return { min: Math.min(...d), max: Math.max(...d), n: d.length, refMax: Math.max(...ref) };
  });
  check(drawn.n > 20 && drawn.min < flexBefore + 2 && drawn.max > target - 1 && Math.abs(drawn.refMax - target) < 0.01,
    'the index flexion plot moved: drawn ' + drawn.min.toFixed(2) + '..' + drawn.max.toFixed(2) + ' deg over ' + drawn.n + ' points, reference up to ' + drawn.refMax.toFixed(2), failures);
  await shot(page, '3_plots_after_jog');

  // ---- performance: five fingers streaming, the plot view drawn ----
  await page.evaluate(() => { window.__ui.perf.intervals = []; window.__ui.perf.latencies = []; window.__ui.perf.drawMs = []; });
  await sleep(5000);
  const perf = await page.evaluate(() => {
    const iv = window.__ui.perf.intervals.slice();
    const inOrder = window.__ui.perf.latencies.slice();  // in the order drawn
    const sorted = (a) => a.slice().sort((x, y) => x - y);
    const q = (a, p) => a[Math.min(a.length - 1, Math.floor(p * (a.length - 1)))];
    const lat = sorted(inOrder);
    const half = Math.floor(inOrder.length / 2);
    const period = 1000 / 60;
    return { frames: iv.length, dropped: iv.filter((x) => x > 1.5 * period).length,
      mean_interval_ms: iv.reduce((a, b) => a + b, 0) / iv.length, samples: lat.length,
      latency_median_ms: q(lat, 0.5), latency_p99_ms: q(lat, 0.99), latency_max_ms: lat[lat.length - 1],
      latency_median_first_half_ms: q(sorted(inOrder.slice(0, half)), 0.5),
      latency_median_second_half_ms: q(sorted(inOrder.slice(half)), 0.5),
      undrawn_at_end: window.__ui.rings.reduce((a, r) => a + r.undrawn.length, 0),
      draw_mean_ms: window.__ui.perf.drawMs.reduce((a, b) => a + b, 0) / window.__ui.perf.drawMs.length,
      draw_max_ms: Math.max(...window.__ui.perf.drawMs), hardware_concurrency: navigator.hardwareConcurrency };
  });
  fs.writeFileSync(path.join(outDir, 'perf.json'), JSON.stringify(perf, null, 2) + '\n');
  console.log('perf: ' + JSON.stringify(perf));
  check(perf.samples > 5 * 100 * 4, 'five fingers at full rate reached the page and were drawn (' + perf.samples + ' samples in 5 s)', failures);
  // No growing backlog: the second half of the window is drawn as promptly as
  // the first, and what arrived is drawn. The figures themselves (frames
  // dropped, median, p99) are reported, not gated: this machine is shared.
  check(perf.latency_median_second_half_ms < perf.latency_median_first_half_ms + 50 && perf.undrawn_at_end < 5 * 25 &&
    perf.latency_p99_ms < 1000,
    'no growing backlog: latency median ' + perf.latency_median_first_half_ms.toFixed(1) + ' ms then ' +
    perf.latency_median_second_half_ms.toFixed(1) + ' ms, p99 ' + perf.latency_p99_ms.toFixed(1) + ' ms, ' +
    perf.dropped + ' of ' + perf.frames + ' frames dropped', failures);

  // ---- export of the shown window: CSV and candump ----
  await page.evaluate(async () => { window.__ui.exportCsv(); await window.__ui.exportCandump(); });
  const exp = await page.evaluate(() => ({ csv: window.__ui.lastCsv.split('\n'), log: window.__ui.lastCandump.split('\n') }));
  const csvIndex = exp.csv.filter((l) => l.startsWith('index,')).length;
  check(exp.csv[0].startsWith('finger,t_s,rx_wall_ms,q0') && csvIndex > 500, 'CSV export of the shown window: ' + csvIndex + ' index rows (> 5 s at 100 Hz)', failures);
  const tpdo1Index = exp.log.filter((l) => / sim 182#/.test(l)).length;
  check(/^\(\d+\.\d{6}\) sim [0-9A-F]{3}#/.test(exp.log[0]) && Math.abs(tpdo1Index - csvIndex) <= 2,
    'candump export of the same window: ' + exp.log.length + ' lines, ' + tpdo1Index + ' TPDO1 of the index (CSV: ' + csvIndex + ')', failures);

  // ---- parameters: edit, diff, commit + verify + store ----
  // A driven finger refuses a parameter write: the index goes idle first (its Idle button).
  await page.evaluate(() => window.__ui.showView('commands'));
  await page.click('#cmd-index button[data-cmd="idle"]');
  await waitFor(page, () => window.__ui.overview.fingers[1].mode === 'idle' && window.__ui.overview.fingers[1].drive === 'idle', null, 3000, 'index idle');
  const key = 'controller.limits.torque_max';
  await page.evaluate(() => window.__ui.showView('params'));
  await waitFor(page, (k) => !!document.querySelector('#params tr[data-key="' + k + '"]'), key, 10000, 'parameter table');
  await page.select('#param-finger', 'index');
  await waitFor(page, () => document.getElementById('params').dataset.finger === 'index', null, 10000, 'index table');
  const before = await page.$eval('#params tr[data-key="' + key + '"] td:nth-child(2)', (td) => td.textContent);
  const newValue = before === '2.4' ? '2.3' : '2.4';
  await page.$eval('input[data-key="' + key + '"]', (inp, v) => { inp.value = v; inp.dispatchEvent(new Event('change')); }, newValue);
  await page.click('#param-preview');
  await waitFor(page, (k) => document.getElementById('param-diff').textContent.includes(k + ' | N m'), key, 5000, 'diff');
  const diffText = await page.$eval('#param-diff', (e) => e.textContent);
  check(diffText.includes(key + ' | N m | ' + before + ' | ' + newValue), 'the diff shows ' + key + ': ' + before + ' -> ' + newValue, failures);
  await shot(page, '4_params_diff');
  await page.click('#param-store');
  await page.click('#param-commit');
  await waitFor(page, () => { const e = document.getElementById('param-result'); return e.className === 'accepted' || e.className === 'refused'; }, null, 10000, 'commit result');
  const result = await page.$eval('#param-result', (e) => e.className + ': ' + e.textContent);
  check(/^accepted: ok, .*verified.*stored/.test(result), 'commit: ' + result, failures);
  await waitFor(page, (a) => { const td = document.querySelector('#params tr[data-key="' + a[0] + '"] td:nth-child(2)'); return td && td.textContent === a[1]; }, [key, newValue], 5000, 'table reloaded');
  await shot(page, '5_params_committed');
  // Another process boots from the flash file (written through on store).
  const got = execFileSync(phalanx, ['params', 'get', key, '--finger', 'index', '--sim-state', ui.stateDir], { encoding: 'utf8' });
  const m = got.match(/^index\s+(\S+) = (\S+) N m/);
  check(m && m[1] === key && Math.abs(Number(m[2]) - Number(newValue)) < 1e-6,
    '`phalanx params get` in another process sees it: ' + got.trim(), failures);

  // ---- a refused value ----
  await page.$eval('input[data-key="' + key + '"]', (inp) => { inp.value = '500'; inp.dispatchEvent(new Event('change')); });
  await page.click('#param-commit');
  await waitFor(page, () => document.getElementById('param-result').className === 'refused', null, 5000, 'refusal');
  const refusal = await page.$eval('#param-result', (e) => e.textContent);
  check(refusal.includes(key) && refusal.includes('nothing changed'), 'a refused value shows its reason: ' + refusal, failures);
  const still = await page.evaluate(async (k) => (await window.__ui.send({ cmd: 'params', finger: 'index' })).data.rows.find((r) => r.key === k).value, key);
  check(still === newValue, 'after the refusal the committed value is still ' + newValue + ' (got ' + still + ')', failures);
  await shot(page, '6_params_refused');

  // ---- the stop button ----
  for (const [f, t] of [['thumb', [20, 5, 30]], ['middle', [30, -5, 20]], ['little', [10, 0, 50]]]) {
    const r = await page.evaluate(async (a) => window.__ui.send({ cmd: 'jog', finger: a[0], target_deg: a[1] }), [f, t]);
    check(r.ok, 'jog ' + f + ' accepted', failures);
  }
  await waitFor(page, () => window.__ui.overview.fingers.filter((f) => f.mode === 'run').length >= 3, null, 3000, 'three fingers run');
  const running = (await overviewOf(page)).filter((f) => f.mode === 'run').map((f) => f.name);
  check(running.length >= 3, 'before stop, running: ' + running.join(', '), failures);
  await page.evaluate(() => window.__ui.showView('overview'));
  await page.click('#stop');
  const allIdle = await waitFor(page, () => window.__ui.overview.fingers.every((f) => f.mode === 'idle' && f.drive === 'idle'), null, 3000, 'all idle');
  check(allIdle, 'the stop button idles every finger: ' + (await overviewOf(page)).map((f) => f.name + ' ' + f.mode).join(', '), failures);
  await shot(page, '7_after_stop');

  // ---- the bus going away, as the page shows it ----
  // The server side (the session notices, says so once, refuses commands,
  // clears when the bus is back) is UiSession.BusThatGoesAwayIsReportedOnceAndClears:
  // --bus sim cannot fail from outside the process. Here: the page renders
  // the live server's overview with the field that test asserts
  // (bus.error) set as the session sets it, and the next real overview
  // clears the banner.
  const banner = await page.evaluate(() => {
    const o = structuredClone(window.__ui.overview);
    o.bus.error = 'send: No such device';
    window.__ui.overview = o;
    renderOverview();
    const el = document.getElementById('bus-alert');
    return { text: el.textContent, shown: !el.classList.contains('hidden') && el.offsetHeight > 0 };
  });
  await shot(page, '7b_bus_gone_banner');
  check(banner.shown && banner.text.startsWith('The bus sim is gone: send: No such device') &&
        banner.text.includes('commands fail until it is back'), 'a bus that goes away is said on a banner: ' + banner.text, failures);
  const cleared = await waitFor(page, () => document.getElementById('bus-alert').classList.contains('hidden'), null, 3000,
                                'banner cleared by the next overview');
  check(cleared, 'the banner goes once the overview says the bus is there', failures);

  // ---- identification of one motor from the page ----
  await page.evaluate(() => window.__ui.showView('identify'));
  await page.select('#id-finger', IDENTIFY_FINGER);
  await page.select('#id-motor', String(IDENTIFY_MOTOR));
  const tId = Date.now();
  await page.click('#id-start');
  const seen = new Set();
  let runningSeen = false;
  let progressShot = false;
  let idState = null;
  while (Date.now() - tId < 110000) {
    idState = await page.evaluate(() => window.__ui.identify && Object.assign({}, window.__ui.identify,
      { text: document.getElementById('id-status').textContent }));
    if (idState && idState.state === 'running' && idState.finger === IDENTIFY_FINGER) {
      runningSeen = true;
      seen.add(idState.phase);
      if (!progressShot && idState.phases.length >= 3) { await shot(page, '9_identify_progress'); progressShot = true; }
    }
    if (idState && idState.state !== 'running' && runningSeen) break;
    await sleep(200);
  }
  const idSeconds = (Date.now() - tId) / 1000;
  console.log('identification of ' + IDENTIFY_FINGER + ' motor ' + IDENTIFY_MOTOR + ': ' + idSeconds.toFixed(1) +
    ' s wall clock; phases seen on the page: ' + [...seen].join(', ') + '; ' + (idState ? idState.text : '-'));
  check(runningSeen && seen.size >= 3 && idState.phases.length >= 3,
    'identification progress per phase on the page: ' + [...seen].join(', ') + ' (' + (idState ? idState.phases.length : 0) + ' phase rows)', failures);
  check(idState && idState.state === 'done', 'identification finished: ' + (idState ? idState.text : 'no state'), failures);
  const plotted = await waitFor(page, () => window.__ui.idPlot && window.__ui.idResult &&
    document.querySelectorAll('#id-fits tbody tr').length >= 5, null, 5000, 'torque-velocity plot');
  const idPlot = await page.evaluate(() => {
    const r = window.__ui.idResult; const p = window.__ui.idPlot;
    return { points: r.points.v.length, series: p.series.map((s) => s.label),
      drawnPoints: p.data[1].filter((v) => v !== null).length,
      routines: [...document.querySelectorAll('#id-fits tbody tr')].map((tr) => tr.dataset.routine),
      thesis: r.fits.find((f) => f.routine === 'thesis'), canvas: !!document.querySelector('#id-plot canvas') };
  });
  check(plotted && idPlot.canvas && idPlot.points > 100 && idPlot.drawnPoints === idPlot.points &&
    ['thesis', 'connette_i_free', 'connette_i_fixed', 'connette_c_fixed'].every((r) => idPlot.series.includes(r) && idPlot.routines.includes(r)) &&
    idPlot.thesis.b > 0 && idPlot.thesis.c > 0,
    'the torque-velocity plot: ' + idPlot.points + ' measured points and the models ' + idPlot.series.slice(2).join(', ') +
    ' (thesis b ' + (idPlot.thesis ? idPlot.thesis.b.toFixed(4) : '?') + ', c ' + (idPlot.thesis ? idPlot.thesis.c.toFixed(4) : '?') + ')', failures);
  await shot(page, '10_identify_result');
  const after = await overviewOf(page);
  check(after[1].nmt === 'operational' && after[1].mode === 'idle', 'after identification the index is operational and idle again (' + after[1].nmt + ', ' + after[1].mode + ')', failures);

  // ---- a page that goes away while jogging: hold, then idle ----
  const page2 = await browser.newPage();
  await page2.goto(ui.url, { waitUntil: 'load' });
  await waitFor(page2, () => window.__ui.hand && window.__ui.ws.readyState === 1, null, 5000, 'second page');
  const j = await page2.evaluate(async () => window.__ui.send({ cmd: 'jog', finger: 'ring', target_deg: [20, 0, 30] }));
  check(j.ok, 'the second page jogs the ring finger', failures);
  await sleep(600);
  const tClose = Date.now();
  await page2.close();
  const held = await waitFor(page, () => { const f = window.__ui.overview.fingers[3]; return f.drive === 'hold' && f.mode === 'run'; }, null, 1500, 'ring held');
  check(held, 'its page went away: the ring finger is held (run, frozen reference)', failures);
  const idled = await waitFor(page, () => { const f = window.__ui.overview.fingers[3]; return f.drive === 'idle' && f.mode === 'idle'; }, null, 3000, 'ring idle');
  const dt = (Date.now() - tClose) / 1000;
  check(idled && dt >= HOLD_TIME_S, 'then idle, ' + dt.toFixed(2) + ' s after the page closed (hold_time ' + HOLD_TIME_S + ' s + overview period)', failures);
  const logText = ui.log();
  check(/ring: its page went away: hold/.test(logText) && /ring: idle after 500 ms of hold/.test(logText), 'hold and idle are in the server\'s log', failures);

  // ---- a viewer without the token ----
  const viewer = await browser.newPage();
  await viewer.goto(ui.url.replace(/\?token=.*/, ''), { waitUntil: 'load' });
  await waitFor(viewer, () => window.__ui.hand && window.__ui.ws.readyState === 1 && document.querySelectorAll('#overview tbody tr').length === 5, null, 5000, 'viewer');
  const vAccess = await viewer.$eval('#access', (e) => e.textContent);
  const vr = await viewer.evaluate(async () => window.__ui.send({ cmd: 'jog', finger: 'index', target_deg: [10, 0, 10] }));
  check(vAccess.startsWith('read-only') && !vr.ok && vr.error.startsWith('read-only'), 'a viewer without the token sees the hand and is read-only (' + vr.error + ')', failures);
  await shot(viewer, '8_viewer_readonly');
  await viewer.close();

  check(consoleErrors.length === 0, 'no errors in the page\'s console' + (consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''), failures);
} finally {
  await browser.close();
  const e = await ui.stop();
  check(e && e.code === 0, 'phalanx ui exits 0 (' + JSON.stringify(e) + ')', failures);
}
console.log('browser stage: ' + ((Date.now() - t0) / 1000).toFixed(1) + ' s; screenshots in ' + outDir);
if (failures.length) {
  console.log(failures.length + ' check(s) failed');
  process.exit(1);
}
console.log('all browser checks passed');
