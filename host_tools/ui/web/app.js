// The page of `phalanx ui`: plain JS with uPlot. It takes this run's token
// from its own URL (never from the server), streams telemetry over one
// WebSocket, plots the last window with min/max decimation per pixel, and
// sends commands as JSON messages. Without a token it is a read-only viewer.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const CAPACITY = 8192;                       // samples kept per finger (> 60 s at 100 Hz)
const COLS = ['q0', 'q1', 'q2', 'r0', 'r1', 'r2', 'v0', 'v1', 'v2', 'tau0', 'tau1', 'tau2', 'cross'];
const JOINTS = ['dist', 'abd', 'flex'];
const JOINT_COLORS = ['#1e88e5', '#43a047', '#e53935'];

const ui = {
  hand: null, writer: false, ws: null, paused: false, pausedAt: 0, nextId: 1, pending: new Map(),
  rings: [], plots: [], overview: null, lastResult: null, staged: {}, paramRows: [],
  perf: { intervals: [], latencies: [], drawMs: [], lastFrame: 0, frames: 0 },
};
window.__ui = ui;

const $ = (id) => document.getElementById(id);
const nowMs = () => performance.timeOrigin + performance.now();

function log(level, text) {
  const d = document.createElement('div');
  d.className = level;
  d.textContent = new Date().toISOString().slice(11, 23) + ' ' + level + ': ' + text;
  $('log').prepend(d);
  while ($('log').childElementCount > 200) $('log').lastChild.remove();
}

// ---- the ring of samples of one finger ------------------------------------
class Ring {
  constructor() {
    this.t = new Float64Array(CAPACITY); this.rx = new Float64Array(CAPACITY);
    this.cols = COLS.map(() => new Float64Array(CAPACITY));
    this.n = 0; this.head = 0; this.undrawn = [];
  }
  push(s) {
    const i = this.head;
    this.t[i] = s[1]; this.rx[i] = s[2];
    for (let c = 0; c < COLS.length; c++) this.cols[c][i] = s[3 + c] === null ? NaN : s[3 + c];
    this.head = (i + 1) % CAPACITY; this.n = Math.min(this.n + 1, CAPACITY);
    this.undrawn.push(s[2]);
  }
  at(k) { return (this.head - this.n + k + CAPACITY) % CAPACITY; }  // k-th oldest
  last() { return this.n ? this.at(this.n - 1) : -1; }
}

// Min/max per pixel column over [t0, t1]: two points per column (the first
// and the second the min and the max in time order), so a spike shows.
function decimate(ring, colIdx, t0, t1, px) {
  const xs = [], ys = colIdx.map(() => []);
  if (!ring.n) return [xs, ...ys];
  const w = (t1 - t0) / px;
  let k = 0;
  while (k < ring.n && ring.t[ring.at(k)] < t0) k++;
  let bucket = -1, lo = [], hi = [], loI = [], hiI = [], tb = 0;
  const flush = () => {
    if (bucket < 0) return;
    xs.push(tb, tb + w / 2);
    colIdx.forEach((c, j) => {
      const first = loI[j] <= hiI[j] ? lo[j] : hi[j];
      const second = loI[j] <= hiI[j] ? hi[j] : lo[j];
      ys[j].push(first, second);
    });
  };
  for (; k < ring.n; k++) {
    const i = ring.at(k);
    const t = ring.t[i];
    if (t > t1) break;
    const b = Math.floor((t - t0) / w);
    if (b !== bucket) {
      flush();
      bucket = b; tb = t0 + b * w;
      lo = colIdx.map(() => Infinity); hi = colIdx.map(() => -Infinity); loI = colIdx.map(() => 0); hiI = colIdx.map(() => 0);
    }
    colIdx.forEach((c, j) => {
      const v = ring.cols[c][i];
      if (Number.isNaN(v)) return;
      if (v < lo[j]) { lo[j] = v; loI[j] = k; }
      if (v > hi[j]) { hi[j] = v; hiI[j] = k; }
    });
  }
  flush();
  ys.forEach((y) => { for (let m = 0; m < y.length; m++) if (!Number.isFinite(y[m])) y[m] = null; });
  return [xs, ...ys];
}

// ---- plots -----------------------------------------------------------------
function detailSpec() {
  const d = $('detail').value;
  if (d === 'vel') return { cols: [6, 7, 8], label: 'deg/s', names: JOINTS.map((j) => 'qd ' + j) };
  if (d === 'tau') return { cols: [9, 10, 11], label: 'N m', names: JOINTS.map((j) => 'tau ' + j) };
  return { cols: [12], label: 'deg', names: ['cross-axis error (base)'] };
}

function makePlot(el, title, names, colors, dashes, label) {
  const series = [{}].concat(names.map((n, i) => ({ label: n, stroke: colors[i], width: 1.2, dash: dashes[i],
    spanGaps: false, points: { show: false } })));
  const opts = { title, width: 540, height: 170, series, scales: { x: { time: false } },
    axes: [{ label: 's' }, { label }], legend: { live: false }, cursor: { drag: { x: true, y: false } } };
  return new uPlot(opts, [[], ...names.map(() => [])], el);
}

function buildPlots() {
  const box = $('plots');
  box.innerHTML = '';
  ui.plots = ui.hand.fingers.map((f, i) => {
    const div = document.createElement('div');
    div.className = 'finger-plots';
    div.id = 'plot-' + f.name;
    div.innerHTML = '<h3>' + f.name + ' (node ' + f.node + ')</h3>';
    box.appendChild(div);
    const pos = makePlot(div, 'position: measured, reference dashed',
      JOINTS.map((j) => j).concat(JOINTS.map((j) => 'ref ' + j)), JOINT_COLORS.concat(JOINT_COLORS),
      [undefined, undefined, undefined, [5, 4], [5, 4], [5, 4]], 'deg');
    const spec = detailSpec();
    const det = makePlot(div, spec.names.join(', '), spec.names, JOINT_COLORS, [], spec.label);
    return { pos, det, spec: $('detail').value, div, index: i };
  });
}

function rebuildDetail() {
  ui.plots.forEach((p) => {
    p.det.destroy();
    const spec = detailSpec();
    p.det = makePlot(p.div, spec.names.join(', '), spec.names, JOINT_COLORS, [], spec.label);
  });
}

function latestTime() {
  let t = 0;
  ui.rings.forEach((r) => { const i = r.last(); if (i >= 0) t = Math.max(t, r.t[i]); });
  return t;
}

function draw() {
  const visible = !$('view-plots').classList.contains('hidden');
  if (!visible || ui.paused || !ui.hand) {
    // Not drawn now: their latency would be the time the view was hidden.
    ui.rings.forEach((r) => { r.undrawn.length = 0; });
    ui.dirty = true;
    return;
  }
  // Redraw only when a batch came in (every stream period) or the view changed.
  if (!ui.dirty && ui.rings.every((r) => r.undrawn.length === 0)) return;
  ui.dirty = false;
  const span = Number($('window').value);
  const t1 = latestTime();
  const t0 = t1 - span;
  const spec = detailSpec();
  ui.plots.forEach((p, i) => {
    const ring = ui.rings[i];
    const px = Math.max(50, Math.floor(p.pos.bbox.width / devicePixelRatio)) || 500;
    p.pos.batch(() => { p.pos.setData(decimate(ring, [0, 1, 2, 3, 4, 5], t0, t1, px), false); p.pos.setScale('x', { min: t0, max: t1 }); });
    p.det.batch(() => { p.det.setData(decimate(ring, spec.cols, t0, t1, px), false); p.det.setScale('x', { min: t0, max: t1 }); });
  });
  // Latency: from each TPDO's receive time on the host to this frame, which draws it.
  const now = nowMs();
  ui.rings.forEach((r) => {
    for (const rx of r.undrawn) ui.perf.latencies.push(now - rx);
    r.undrawn.length = 0;
  });
  if (ui.perf.latencies.length > 200000) ui.perf.latencies.splice(0, 100000);
}

function frame(ts) {
  if (ui.perf.lastFrame) ui.perf.intervals.push(ts - ui.perf.lastFrame);
  if (ui.perf.intervals.length > 200000) ui.perf.intervals.splice(0, 100000);
  ui.perf.lastFrame = ts;
  ui.perf.frames++;
  const d0 = performance.now();
  draw();
  ui.perf.drawMs.push(performance.now() - d0);
  if (ui.perf.drawMs.length > 100000) ui.perf.drawMs.splice(0, 50000);
  requestAnimationFrame(frame);
}

function perfSummary() {
  const iv = ui.perf.intervals.slice(-600);
  const period = 1000 / 60;
  const dropped = iv.filter((x) => x > 1.5 * period).length;
  const lat = ui.perf.latencies.slice(-5000).sort((a, b) => a - b);
  const q = (p) => (lat.length ? lat[Math.min(lat.length - 1, Math.floor(p * (lat.length - 1)))] : NaN);
  return { frames: iv.length, dropped, median_ms: q(0.5), p99_ms: q(0.99) };
}

// ---- the WebSocket -----------------------------------------------------------
function send(msg) {
  return new Promise((resolve) => {
    if (!ui.ws || ui.ws.readyState !== WebSocket.OPEN) { resolve({ ok: false, error: 'not connected' }); return; }
    const id = ui.nextId++;
    ui.pending.set(id, resolve);
    ui.ws.send(JSON.stringify(Object.assign({ id }, msg)));
  });
}

function onResult(m) {
  const r = ui.pending.get(m.id);
  ui.pending.delete(m.id);
  ui.lastResult = m;
  if (!m.ok) log('error', m.error);
  if (r) r(m);
}

function connect() {
  const ws = new WebSocket('ws://' + location.host + '/ws' + (token ? '?token=' + encodeURIComponent(token) : ''));
  ui.ws = ws;
  ws.onopen = () => { $('conn').textContent = 'connected'; $('conn').className = 'badge ok'; };
  ws.onclose = () => {
    $('conn').textContent = 'disconnected: the dashboard or its bus went away'; $('conn').className = 'badge bad';
    log('error', 'connection closed; reconnecting in 2 s');
    for (const r of ui.pending.values()) r({ ok: false, error: 'connection closed' });
    ui.pending.clear();
    setTimeout(connect, 2000);
  };
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { log('error', 'malformed message from the server'); return; }
    if (m.t === 'tel') {
      for (const s of m.s) if (ui.rings[s[0]]) ui.rings[s[0]].push(s);
    } else if (m.t === 'ov') {
      ui.overview = m; renderOverview();
    } else if (m.t === 'hello') {
      const first = !ui.hand;
      ui.hand = m; ui.writer = m.writer;
      if (first) setup();
      $('access').textContent = ui.writer ? 'control (token)' : 'read-only (no token)';
      $('access').className = 'badge ' + (ui.writer ? 'ok' : 'ro');
      document.body.classList.toggle('readonly', !ui.writer);  // the server refuses their writes anyway
    } else if (m.t === 'res') {
      onResult(m);
    } else if (m.t === 'log') {
      log(m.level, m.text);
    }
  };
}

// ---- overview ----------------------------------------------------------------
function renderOverview() {
  const tb = $('overview').querySelector('tbody');
  tb.innerHTML = '';
  for (const f of ui.overview.fingers) {
    const tr = document.createElement('tr');
    tr.dataset.finger = f.name;
    if (f.temperature) tr.dataset.temperature = f.temperature.join(',');
    if (f.can) tr.dataset.can = [f.can.tec, f.can.rec, f.can.bus_off, f.can.rx_overruns, f.can.tx_errors].join(',');
    // Temperatures and the finger's CAN counters by SDO at a low rate: '-' until read once.
    const temp = f.temperature ? f.temperature.map((t) => t.toFixed(1)).join(' / ') + ' degC' : '-';
    const can = f.can;
    const cells = [f.name, f.node, f.nmt, f.mode, f.fault, f.drive + (f.owned ? ' (page)' : ''), f.crc, f.stored_crc,
      temp, can ? can.tec + ' / ' + can.rec : '-', can ? can.bus_off + ' / ' + can.rx_overruns + ' / ' + can.tx_errors : '-',
      f.tpdos, f.emcy ? f.emcy + ' (' + f.last_emcy + ')' : 0, f.poll_error || 'ok'];
    cells.forEach((c, k) => {
      const td = document.createElement('td');
      td.textContent = c;
      if (k === 4 && f.fault !== 'none') td.className = 'fault';
      tr.appendChild(td);
    });
    tb.appendChild(tr);
    const st = document.getElementById('state-' + f.name);
    if (st) st.textContent = 'mode ' + f.mode + ', fault ' + f.fault + ', drive ' + f.drive;
  }
  renderIdentify(ui.overview.identify);
  const b = ui.overview.bus;
  // The bus went away (the dashboard still runs): said on a banner until it is back.
  $('bus-alert').textContent = b.error ? 'The bus ' + b.name + ' is gone: ' + b.error +
    '. No finger is driven; commands fail until it is back.' : '';
  $('bus-alert').classList.toggle('hidden', !b.error);
  $('bus').textContent = 'bus ' + b.name + ': load ' + (100 * b.load).toFixed(1) + ' %, frames rx ' + b.frames_rx +
    ', tx ' + b.frames_tx + ', send errors ' + b.send_errors + (b.last_error ? ' (' + b.last_error + ')' : '');
}

// ---- commands ------------------------------------------------------------------
function currentDeg(i) {
  const r = ui.rings[i]; const k = r.last();
  return k < 0 ? [0, 0, 0] : [r.cols[0][k], r.cols[1][k], r.cols[2][k]];
}

function buildCommands() {
  const box = $('commands');
  box.innerHTML = '';
  ui.hand.fingers.forEach((f, i) => {
    const d = document.createElement('div');
    d.className = 'cmd-finger';
    d.id = 'cmd-' + f.name;
    d.innerHTML = '<h3>' + f.name + ' <span id="state-' + f.name + '"></span></h3>';
    for (const [label, cmd] of [['Run (hold here)', 'run'], ['Idle', 'idle'], ['Clear fault', 'clear_fault']]) {
      const b = document.createElement('button');
      b.textContent = label; b.dataset.cmd = cmd;
      b.onclick = async () => { const r = await send({ cmd, finger: f.name }); if (r.ok) log('info', f.name + ': ' + cmd); };
      d.appendChild(b);
    }
    d.appendChild(document.createElement('br'));
    JOINTS.forEach((j, a) => {
      const lab = document.createElement('label');
      const lo = f.lo_deg[a], hi = f.hi_deg[a];
      lab.innerHTML = j + ' [' + lo.toFixed(1) + ', ' + hi.toFixed(1) + '] deg ';
      const s = document.createElement('input');
      s.type = 'range'; s.min = lo; s.max = hi; s.step = 0.1; s.value = Math.min(hi, Math.max(lo, 0));
      s.id = 'jog-' + f.name + '-' + j;
      const out = document.createElement('span');
      out.textContent = Number(s.value).toFixed(1);
      s.oninput = () => { out.textContent = Number(s.value).toFixed(1); };
      s.onchange = () => jog(i);
      lab.appendChild(s); lab.appendChild(out);
      d.appendChild(lab);
    });
    box.appendChild(d);
  });
}

function syncSliders(i) {
  const f = ui.hand.fingers[i];
  const q = currentDeg(i);
  JOINTS.forEach((j, a) => {
    const s = $('jog-' + f.name + '-' + j);
    s.value = Math.min(f.hi_deg[a], Math.max(f.lo_deg[a], q[a]));
    s.nextSibling.textContent = Number(s.value).toFixed(1);
  });
}

async function jog(i) {
  const f = ui.hand.fingers[i];
  // The sliders are clamped to the joint ranges; the server checks again.
  const target = JOINTS.map((j, a) => {
    const v = Number($('jog-' + f.name + '-' + j).value);
    return Math.min(f.hi_deg[a], Math.max(f.lo_deg[a], v));
  });
  const r = await send({ cmd: 'jog', finger: f.name, target_deg: target });
  if (r.ok) log('info', f.name + ': jog to ' + target.map((x) => x.toFixed(1)).join(', ') + ' deg in ' + r.data.duration_s.toFixed(2) + ' s');
  return r;
}

// ---- parameters -------------------------------------------------------------------
async function loadParams() {
  const finger = $('param-finger').value;
  const r = await send({ cmd: 'params', finger });
  if (!r.ok) { $('param-result').textContent = r.error; $('param-result').className = 'refused'; return; }
  ui.paramRows = r.data.rows;
  ui.staged = {};
  $('params').dataset.finger = r.data.finger;
  renderParams();
  $('param-diff').textContent = 'committed CRC ' + r.data.crc + ', stored CRC ' + r.data.stored_crc + '; no staged edits';
}

function renderParams() {
  const tb = $('params').querySelector('tbody');
  tb.innerHTML = '';
  const filter = $('param-filter').value;
  for (const row of ui.paramRows) {
    if (filter && !row.key.includes(filter)) continue;
    const tr = document.createElement('tr');
    tr.dataset.key = row.key;
    const range = row.type === 'real' ? '[' + row.min + ', ' + row.max + ']' : (row.type === 'bool' ? 'true/false' : row.choices.join(' | '));
    for (const c of [row.key, row.value, row.unit, range]) {
      const td = document.createElement('td'); td.textContent = c; tr.appendChild(td);
    }
    const td = document.createElement('td');
    const inp = document.createElement('input');
    inp.size = 12; inp.title = row.help;
    inp.dataset.key = row.key;
    if (row.key in ui.staged) { inp.value = ui.staged[row.key]; inp.className = 'staged'; }
    inp.onchange = () => {
      if (inp.value === '' || inp.value === row.value) { delete ui.staged[row.key]; inp.className = ''; } else { ui.staged[row.key] = inp.value; inp.className = 'staged'; }
      showStaged();
    };
    td.appendChild(inp); tr.appendChild(td);
    tb.appendChild(tr);
  }
}

function showStaged() {
  const keys = Object.keys(ui.staged);
  $('param-diff').textContent = keys.length ? 'staged (not sent): ' + keys.map((k) => k + ' = ' + ui.staged[k]).join(', ') : 'no staged edits';
}

function showDiff(changes) {
  $('param-diff').textContent = 'parameter | unit | committed | new\n' +
    changes.map((c) => c.key + ' | ' + c.unit + ' | ' + c.from + ' | ' + c.to).join('\n');
}

async function previewParams() {
  const r = await send({ cmd: 'params_diff', finger: $('param-finger').value, edits: ui.staged });
  showResult(r, 'diff: the finger would accept it (nothing sent yet)');
  if (r.ok) showDiff(r.data.changes);
  return r;
}

async function commitParams() {
  const store = $('param-store').checked;
  $('param-result').textContent = 'writing...'; $('param-result').className = '';
  const r = await send({ cmd: 'params_commit', finger: $('param-finger').value, edits: ui.staged, store });
  showResult(r, r.ok ? r.data.summary : '');
  if (r.ok) { showDiff(r.data.changes); const d = $('param-diff').textContent; await loadParams(); $('param-diff').textContent = d; }
  return r;
}

function showResult(r, okText) {
  $('param-result').textContent = r.ok ? okText : 'refused: ' + r.error;
  $('param-result').className = r.ok ? 'accepted' : 'refused';
}

// ---- identification ---------------------------------------------------------------
async function startIdentify() {
  const finger = $('id-finger').value;
  const motor = Number($('id-motor').value);
  ui.idShown = null;
  // The last run's plot and fits go: what is shown belongs to this run.
  if (ui.idPlot) { ui.idPlot.destroy(); ui.idPlot = null; }
  ui.idResult = null;
  $('id-fits').querySelector('tbody').innerHTML = '';
  const r = await send({ cmd: 'identify', finger, motor });
  $('id-status').textContent = r.ok ? finger + ' motor ' + motor + ': started' : 'refused: ' + r.error;
  $('id-status').className = r.ok ? '' : 'refused';
  return r;
}

function renderIdentify(s) {
  if (!s || !s.state) return;
  ui.identify = s;
  const where = s.finger + ' motor ' + s.motor;
  let text;
  if (s.state === 'running') {
    text = where + ': running, phase ' + s.phase + (s.run ? ', run ' + s.run : '') + ', ' + s.samples +
      ' samples logged, ' + s.elapsed_s.toFixed(1) + ' s';
  } else if (s.state === 'done') {
    text = s.summary;
  } else {
    text = where + ': failed: ' + s.error;
  }
  $('id-status').textContent = text;
  $('id-status').className = s.state === 'failed' ? 'refused' : (s.state === 'done' ? 'accepted' : '');
  $('id-status').dataset.state = s.state;
  const tb = $('id-phases').querySelector('tbody');
  tb.innerHTML = '';
  (s.phases || []).forEach((p, k) => {
    const tr = document.createElement('tr');
    const last = k === s.phases.length - 1;
    for (const c of [p.phase + (last && s.state === 'running' ? ' (now)' : ''), p.run, p.from_s.toFixed(2)]) {
      const td = document.createElement('td'); td.textContent = c; tr.appendChild(td);
    }
    tb.appendChild(tr);
  });
  if (s.state === 'done' && ui.idShown !== s.summary) { ui.idShown = s.summary; loadIdentifyResult(); }
}

const FIT_COLORS = { thesis: '#e53935', connette_i_free: '#1e88e5', connette_i_fixed: '#43a047', connette_c_fixed: '#fb8c00' };

// The torque-velocity plot (Fig 2.2/2.3): the measured points of the friction
// runs and each fitted model's curve, as the server computed them.
async function loadIdentifyResult() {
  const res = await fetch('/api/identify');
  const r = await res.json();
  ui.idResult = r;
  if (!r || !r.points) return;
  const curves = r.fits.filter((f) => f.curve);
  // One x axis for uPlot: the points (no line) and the grid (the curves), merged in order.
  const rows = [];
  r.points.v.forEach((v, k) => rows.push([v, r.points.tau[k], null]));
  r.grid.forEach((v, k) => rows.push([v, null, k]));
  rows.sort((a, b) => a[0] - b[0]);
  const data = [rows.map((x) => x[0]), rows.map((x) => x[1])];
  curves.forEach((f) => data.push(rows.map((x) => (x[2] === null ? null : f.curve[x[2]]))));
  const series = [{}, { label: 'tau_est = kt u (measured)', stroke: '#555', paths: () => null,
    points: { show: true, size: 3, fill: '#555' } }];
  curves.forEach((f) => series.push({ label: f.routine, stroke: FIT_COLORS[f.routine] || '#000', width: 2, spanGaps: true,
    points: { show: false } }));
  if (ui.idPlot) ui.idPlot.destroy();
  $('id-plot').innerHTML = '';
  ui.idPlot = new uPlot({ title: r.finger + ' motor ' + r.motor + ': torque against velocity with the fitted models',
    width: 900, height: 420, series, scales: { x: { time: false } },
    axes: [{ label: 'velocity (rad/s)' }, { label: 'torque (N m)' }], legend: { live: false } }, data, $('id-plot'));
  const tb = $('id-fits').querySelector('tbody');
  tb.innerHTML = '';
  for (const f of r.fits) {
    const tr = document.createElement('tr');
    tr.dataset.routine = f.routine;
    for (const c of [f.routine, f.b.toFixed(4), f.c.toFixed(4), f.I.toExponential(3), f.condition.toPrecision(3),
      f.sse.toPrecision(3), f.feasible ? 'yes' : 'no', f.reasons.join('; ')]) {
      const td = document.createElement('td'); td.textContent = c; tr.appendChild(td);
    }
    tb.appendChild(tr);
  }
}

// ---- export --------------------------------------------------------------------------
function shownWindow() {
  const span = Number($('window').value);
  const t1 = latestTime();
  return [t1 - span, t1];
}

function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function exportCsv() {
  const [t0, t1] = shownWindow();
  let out = 'finger,t_s,rx_wall_ms,' + COLS.join(',') + '\n';
  ui.rings.forEach((r, i) => {
    for (let k = 0; k < r.n; k++) {
      const j = r.at(k);
      if (r.t[j] < t0 || r.t[j] > t1) continue;
      out += ui.hand.fingers[i].name + ',' + r.t[j] + ',' + r.rx[j] + ',' + COLS.map((c, m) => (Number.isNaN(r.cols[m][j]) ? '' : r.cols[m][j])).join(',') + '\n';
    }
  });
  ui.lastCsv = out;
  download('phalanx-window.csv', out, 'text/csv');
}

async function exportCandump() {
  // The same window in wall-clock time: the receive times of its first and last samples.
  const [t0, t1] = shownWindow();
  let lo = Infinity, hi = -Infinity;
  ui.rings.forEach((r) => { for (let k = 0; k < r.n; k++) { const j = r.at(k); if (r.t[j] >= t0 && r.t[j] <= t1) { lo = Math.min(lo, r.rx[j]); hi = Math.max(hi, r.rx[j]); } } });
  if (!Number.isFinite(lo)) { log('error', 'nothing in the shown window'); return; }
  const res = await fetch('/api/candump?from=' + lo + '&to=' + hi);
  const text = await res.text();
  ui.lastCandump = text;
  download('phalanx-window.log', text, 'text/plain');
}

// ---- setup ------------------------------------------------------------------------------
function showView(name) {
  document.querySelectorAll('.view').forEach((v) => v.classList.toggle('hidden', v.id !== 'view-' + name));
  document.querySelectorAll('.tab').forEach((t) => t.classList.toggle('active', t.dataset.view === name));
  if (name === 'commands' && ui.hand) ui.hand.fingers.forEach((f, i) => syncSliders(i));
  if (name === 'params' && ui.paramRows.length === 0) loadParams();
}

function setup() {
  $('hand-name').textContent = ui.hand.name + ' on ' + ui.hand.bus;
  ui.rings = ui.hand.fingers.map(() => new Ring());
  buildPlots();
  buildCommands();
  const sel = $('param-finger');
  sel.innerHTML = '';
  for (const f of ui.hand.fingers) { const o = document.createElement('option'); o.value = o.textContent = f.name; sel.appendChild(o); }
  $('id-finger').innerHTML = sel.innerHTML;
}

document.querySelectorAll('.tab').forEach((t) => { t.onclick = () => showView(t.dataset.view); });
$('stop').onclick = async () => { const r = await send({ cmd: 'stop' }); log(r.ok ? 'info' : 'error', r.ok ? 'stop: every finger idle' : r.error); };
$('pause').onclick = () => { ui.paused = !ui.paused; ui.dirty = true; $('pause').textContent = ui.paused ? 'Resume' : 'Pause'; };
$('detail').onchange = () => { rebuildDetail(); ui.dirty = true; };
$('window').onchange = () => { ui.dirty = true; };
$('export-csv').onclick = exportCsv;
$('export-candump').onclick = exportCandump;
$('param-finger').onchange = loadParams;
$('id-start').onclick = startIdentify;
$('param-reload').onclick = loadParams;
$('param-filter').oninput = renderParams;
$('param-preview').onclick = previewParams;
$('param-commit').onclick = commitParams;
$('param-discard').onclick = () => { ui.staged = {}; renderParams(); showStaged(); };
setInterval(() => { if (!$('view-plots').classList.contains('hidden')) { const p = perfSummary(); $('perf').textContent = 'frames ' + p.frames + ', dropped ' + p.dropped + ', latency median ' + p.median_ms.toFixed(1) + ' ms, p99 ' + p.p99_ms.toFixed(1) + ' ms'; } }, 1000);
ui.perfSummary = perfSummary; ui.exportCsv = exportCsv; ui.exportCandump = exportCandump; ui.send = send; ui.jog = jog; ui.showView = showView;
ui.startIdentify = startIdentify;
connect();
requestAnimationFrame(frame);
