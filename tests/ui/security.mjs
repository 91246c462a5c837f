// Security tests of `phalanx ui` (issue 13), with node's own http/net (no
// browser): a write without the token gets 403 and changes nothing; a
// foreign Host or Origin is refused (a WebSocket upgrade with a 403 before
// the handshake); a 10 MB
// request is refused (413) before it is read and the server carries on; a
// WebSocket message above the limit closes that connection only, and the
// server's memory comes back (RSS measured); malformed messages get a
// clear error. Usage: node security.mjs PHALANX OUT_DIR
import fs from 'node:fs';
import net from 'node:net';
import { startUi, check } from './ui_process.mjs';

const [phalanx, outDir] = process.argv.slice(2);
const failures = [];

function request(port, { method = 'GET', path = '/', headers = {}, body = null }) {
  // Raw HTTP/1.1 so that Host and Origin are exactly what the test says.
  return new Promise((resolve, reject) => {
    const s = net.connect(port, '127.0.0.1');
    let data = Buffer.alloc(0);
    const h = Object.assign({ Host: '127.0.0.1:' + port, Connection: 'close' }, headers);
    if (body !== null) h['Content-Length'] = Buffer.byteLength(body);
    s.on('connect', () => {
      s.write(method + ' ' + path + ' HTTP/1.1\r\n' + Object.entries(h).map(([k, v]) => k + ': ' + v).join('\r\n') + '\r\n\r\n');
      if (body !== null) s.write(body);
    });
    s.on('data', (d) => { data = Buffer.concat([data, d]); });
    s.on('error', (e) => (data.length ? resolve(parse(data)) : reject(e)));
    s.on('close', () => resolve(parse(data)));
    s.setTimeout(15000, () => { s.destroy(); reject(new Error('timeout')); });
  });
  function parse(buf) {
    const text = buf.toString('utf8');
    const status = Number((text.match(/^HTTP\/1\.1 (\d+)/) || [])[1] || 0);
    const body = text.slice(text.indexOf('\r\n\r\n') + 4);
    return { status, body, text };
  }
}

function wsUpgrade(port, { origin, token, host } = {}) {
  // Resolves with the status and, for a refusal, the whole body (by its Content-Length).
  return new Promise((resolve) => {
    const s = net.connect(port, '127.0.0.1');
    let data = Buffer.alloc(0);
    let done = false;
    const result = () => {
      const text = data.toString('latin1');
      const end = text.indexOf('\r\n\r\n');
      const head = end < 0 ? text : text.slice(0, end);
      return { status: Number((head.match(/^HTTP\/1\.1 (\d+)/) || [])[1] || 0), head,
        body: end < 0 ? '' : data.subarray(end + 4).toString('utf8'), socket: s };
    };
    const finish = (r) => { if (!done) { done = true; resolve(r); } };
    s.on('connect', () => {
      s.write('GET /ws' + (token ? '?token=' + token : '') + ' HTTP/1.1\r\nHost: ' + (host || '127.0.0.1:' + port) +
        '\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n' +
        'Sec-WebSocket-Version: 13\r\n' + (origin ? 'Origin: ' + origin + '\r\n' : '') + '\r\n');
    });
    s.on('data', (d) => {
      if (done) return;
      data = Buffer.concat([data, d]);
      const r = result();
      const len = Number((r.head.match(/\r\nContent-Length: *(\d+)/i) || [])[1] || 0);
      if (r.head.length < data.length && (r.status === 101 || Buffer.byteLength(r.body) >= len)) finish(r);
    });
    s.on('error', () => finish(result()));
    s.on('close', () => finish(result()));
    s.setTimeout(5000, () => { s.destroy(); finish({ status: -1, head: '', body: '', socket: s }); });
  });
}

// A masked client frame (RFC 6455) of `payload`.
function wsFrame(payload) {
  const len = payload.length;
  let header;
  if (len < 126) header = Buffer.from([0x81, 0x80 | len]);
  else if (len < 65536) { header = Buffer.alloc(4); header[0] = 0x81; header[1] = 0x80 | 126; header.writeUInt16BE(len, 2); }
  else { header = Buffer.alloc(10); header[0] = 0x81; header[1] = 0x80 | 127; header.writeBigUInt64BE(BigInt(len), 2); }
  const mask = Buffer.from([1, 2, 3, 4]);
  const body = Buffer.from(payload);
  for (let i = 0; i < body.length; i++) body[i] ^= mask[i & 3];
  return Buffer.concat([header, mask, body]);
}

const post = (port, cmd, headers = {}) =>
  request(port, { method: 'POST', path: '/api/command', headers: Object.assign({ 'Content-Type': 'application/json' }, headers), body: JSON.stringify(cmd) });

const ui = await startUi(phalanx, outDir);
try {
  const { port, token } = ui;
  const kp = 'controller.limits.torque_max';
  const before = JSON.parse((await post(port, { cmd: 'params', finger: 'index' })).body);
  check(before.ok === true, 'a read (the parameter table) needs no token', failures);
  const kpBefore = before.data.rows.find((r) => r.key === kp).value;
  check(kpBefore === '2.5', 'the table shows ' + kp + ' = 2.5 (got "' + kpBefore + '")', failures);

  // Writes without the token: 403, and nothing changes.
  const noTok = await post(port, { cmd: 'params_commit', finger: 'index', edits: { [kp]: '9.5' }, store: true });
  check(noTok.status === 403, 'params_commit without the token: 403 (got ' + noTok.status + ')', failures);
  const badTok = await post(port, { cmd: 'jog', finger: 'index', target_deg: [10, 0, 40] }, { 'X-Phalanx-Token': 'f'.repeat(32) });
  check(badTok.status === 403, 'jog with a wrong token: 403 (got ' + badTok.status + ')', failures);
  const runNoTok = await post(port, { cmd: 'run', finger: 'thumb' });
  check(runNoTok.status === 403, 'run without the token: 403', failures);
  await new Promise((r) => setTimeout(r, 600));
  const after = JSON.parse((await post(port, { cmd: 'params', finger: 'index' })).body);
  check(after.data.rows.find((r) => r.key === kp).value === kpBefore && after.data.crc === before.data.crc,
    'after the refused writes the committed set is unchanged (' + kp + ' = ' + kpBefore + ', CRC ' + after.data.crc + ')', failures);
  const ov = JSON.parse((await request(port, { path: '/api/overview' })).body);
  check(ov.fingers.every((f) => f.mode === 'idle' && f.drive === 'idle'), 'after the refused writes every finger is still idle', failures);
  // The token itself is never served: not in the page, not in the hand model.
  const page = await request(port, { path: '/' });
  const model = await request(port, { path: '/api/hand' });
  check(page.status === 200 && !page.text.includes(token) && !model.text.includes(token), 'the token is in neither the page nor the API', failures);

  // Host and Origin.
  const rebind = await request(port, { path: '/api/overview', headers: { Host: 'evil.example:' + port } });
  check(rebind.status === 403, 'a foreign Host (DNS rebinding) gets 403', failures);
  // A CORS preflight is no way around the gate: civetweb would answer it
  // itself (Access-Control-Allow-Origin: *) before any handler.
  const preflight = await request(port, { method: 'OPTIONS', path: '/api/command', headers: { Origin: 'http://evil.example',
    'Access-Control-Request-Method': 'POST', 'Access-Control-Request-Headers': 'X-Phalanx-Token' } });
  check(preflight.status === 403 && !/\r\nAccess-Control-Allow-/i.test(preflight.text),
    'a CORS preflight from a foreign Origin gets 403 and no Access-Control-Allow-* (status ' + preflight.status + ')', failures);
  const foreignPost = await post(port, { cmd: 'stop' }, { 'X-Phalanx-Token': token, Origin: 'http://evil.example' });
  check(foreignPost.status === 403, 'a write from a foreign Origin gets 403 even with the token', failures);
  // A WebSocket from a foreign page: an HTTP 403 with the reason, before any
  // handshake (no 101, no frames), logged once; a command sent on that socket
  // regardless (with the token, even) does nothing, and the server closes it.
  const refusalsBefore = (ui.log().match(/refused a WebSocket/g) || []).length;
  const wsForeign = await wsUpgrade(port, { origin: 'http://evil.example', token });
  let foreignClosed = false;
  wsForeign.socket.on('close', () => { foreignClosed = true; });
  wsForeign.socket.on('error', () => {});
  let foreignReason = '';
  try { foreignReason = JSON.parse(wsForeign.body).error || ''; } catch (e) { foreignReason = 'not JSON: ' + wsForeign.body; }
  check(wsForeign.status === 403 && foreignReason.includes("Origin 'http://evil.example' is not this server's page"),
    'a WebSocket from a foreign Origin gets 403 before the handshake (status ' + wsForeign.status + ': ' + foreignReason + ')', failures);
  check(!/\r\nSec-WebSocket-Accept:/i.test(wsForeign.head), 'the refusal carries no WebSocket handshake', failures);
  if (!wsForeign.socket.destroyed) wsForeign.socket.write(wsFrame(JSON.stringify({ cmd: 'jog', finger: 'thumb', target_deg: [20, 0, 30], id: 1 })));
  await new Promise((r) => setTimeout(r, 700));
  const ovForeign = JSON.parse((await request(port, { path: '/api/overview' })).body);
  check(ovForeign.fingers.every((f) => f.mode === 'idle' && f.drive === 'idle'), 'a jog sent on the refused socket moves nothing: every finger idle', failures);
  check(foreignClosed || wsForeign.socket.destroyed, 'the server closed the refused socket', failures);
  wsForeign.socket.destroy();
  const wsRebind = await wsUpgrade(port, { host: 'evil.example:' + port, token });
  check(wsRebind.status === 403 && wsRebind.body.includes('DNS rebinding'), 'a WebSocket under a foreign Host gets 403 (' + wsRebind.status + ': ' + wsRebind.body + ')', failures);
  wsRebind.socket.destroy();
  const refusalLines = ui.log().split('\n').filter((l) => /refused a WebSocket/.test(l)).slice(refusalsBefore);
  check(refusalLines.length === 2 && /403 before the handshake\): Origin 'http:\/\/evil\.example'/.test(refusalLines[0]) &&
    /403 before the handshake\): Host 'evil\.example:/.test(refusalLines[1]),
    'each refusal is logged once with its reason: ' + JSON.stringify(refusalLines), failures);
  const wsOwn = await wsUpgrade(port, { origin: 'http://127.0.0.1:' + port, token });
  check(wsOwn.status === 101, 'a WebSocket from the page\'s own Origin is accepted (101)', failures);

  // Malformed messages on the WebSocket: a clear error, the connection lives on.
  let got = '';
  wsOwn.socket.on('data', (d) => { got += d.toString('latin1'); });
  wsOwn.socket.write(wsFrame('{not json'));
  wsOwn.socket.write(wsFrame(JSON.stringify({ cmd: 'jog', finger: 'index', target_deg: [10, 0, 170], id: 7 })));
  wsOwn.socket.write(wsFrame(JSON.stringify({ cmd: 'params_commit', finger: 'index', edits: { 'no.such.key': 1 }, id: 8 })));
  wsOwn.socket.write(wsFrame(JSON.stringify({ cmd: 'fly', id: 9 })));
  await new Promise((r) => setTimeout(r, 1500));
  check(got.includes('malformed message (not JSON)'), 'malformed JSON: "malformed message" answered', failures);
  check(/jog refused, nothing sent: flex 170.00 deg is outside/.test(got), 'a jog outside the joint range is refused, nothing sent', failures);
  check(got.includes("no parameter 'no.such.key'"), 'an unknown parameter name is refused by name', failures);
  check(got.includes("unknown command 'fly'"), 'an unknown command is refused by name', failures);
  const log = ui.log();
  check(log.includes('refused a message') && log.includes('jog refused'), 'the refusals are in the server\'s log too', failures);

  // 10 MB. An HTTP body is refused by its Content-Length before it is read
  // (413). A WebSocket frame cannot be refused early: civetweb 1.15 reads a
  // whole frame into one malloc'd buffer before the data handler sees its
  // length (no option, no hook), and the handler then closes that connection.
  // So the harm is measured: the server's resident memory (VmRSS) before and
  // after, its peak (VmHWM), that the command in the frame is not applied,
  // and that the server and the open page carry on meanwhile.
  const mem = () => {
    const st = fs.readFileSync('/proc/' + ui.child.pid + '/status', 'utf8');
    return { rss: Number(st.match(/VmRSS:\s+(\d+)/)[1]), hwm: Number(st.match(/VmHWM:\s+(\d+)/)[1]) };  // kB
  };
  const mb = (kb) => (kb / 1024).toFixed(1) + ' MB';
  const m0 = mem();
  const big = 'x'.repeat(10 * 1024 * 1024);
  const t0 = Date.now();
  const huge = await request(port, { method: 'POST', path: '/api/command', body: big });
  const m1 = mem();
  check(huge.status === 413, 'a 10 MB request gets 413 (in ' + (Date.now() - t0) + ' ms; RSS ' + mb(m0.rss) + ' -> ' +
    mb(m1.rss) + ', peak ' + mb(m1.hwm) + ')', failures);
  check(m1.hwm - m0.hwm < 2048, 'the 10 MB body is not buffered: peak RSS grew ' + mb(m1.hwm - m0.hwm), failures);
  const stillOk = await request(port, { path: '/api/overview' });
  check(stillOk.status === 200 && ui.alive(), 'after the 10 MB request the server answers and runs', failures);

  const FRAMES = 4;  // one after another, each on its own connection (civetweb gives each its own worker)
  const pageBytes = () => got.length;
  const frameMs = [];
  for (let i = 0; i < FRAMES; i++) {
    const wsBig = await wsUpgrade(port, { origin: 'http://127.0.0.1:' + port, token });
    const tf = Date.now();
    const closed = new Promise((r) => { wsBig.socket.on('close', r); wsBig.socket.on('error', r); });
    wsBig.socket.write(wsFrame(JSON.stringify({ cmd: 'jog', finger: 'thumb', target_deg: [20, 0, 30], pad: 'y'.repeat(10 * 1024 * 1024) })));
    const timedOut = await Promise.race([closed.then(() => false), new Promise((r) => setTimeout(() => r(true), 5000))]);
    frameMs.push(timedOut ? -1 : Date.now() - tf);
    wsBig.socket.destroy();
  }
  check(frameMs.every((t) => t >= 0), FRAMES + ' WebSocket messages of 10 MB each close their connection (after ' + frameMs.join(', ') + ' ms)', failures);
  const bytesBefore = pageBytes();
  const tOv = Date.now();
  const ov2 = JSON.parse((await request(port, { path: '/api/overview' })).body);
  const ovMs = Date.now() - tOv;
  check(ui.alive() && ov2.fingers.length === 5 && ov2.fingers.every((f) => f.mode === 'idle' && f.drive === 'idle') && ovMs < 1000,
    'after them the server serves the overview in ' + ovMs + ' ms; the jog inside them was not applied (every finger idle)', failures);
  const wsAfter = await wsUpgrade(port, { origin: 'http://127.0.0.1:' + port });
  check(wsAfter.status === 101, 'a new WebSocket after them is accepted (101)', failures);
  wsAfter.socket.destroy();
  await new Promise((r) => setTimeout(r, 500));
  check(pageBytes() > bytesBefore, 'the page\'s own WebSocket kept streaming (' + (pageBytes() - bytesBefore) + ' bytes in 0.5 s after)', failures);
  const m2 = mem();
  const log10 = ui.log().split('\n').filter((l) => /closed a WebSocket: message of 10485/.test(l)).length;
  check(log10 === FRAMES, 'each is one line in the server\'s log (' + log10 + ')', failures);
  // Each frame is held whole while it arrives (peak ~ +10 MB); what must not
  // happen is that each worker keeps its 10 MB after the frame is freed.
  console.log('memory: RSS ' + mb(m1.rss) + ' before ' + FRAMES + ' WebSocket frames of 10 MB, ' + mb(m2.rss) +
    ' after (' + mb(m2.rss - m1.rss) + '); peak ' + mb(m2.hwm) + ' (+' + mb(m2.hwm - m1.rss) + ')');
  check(m2.rss - m1.rss < 8 * 1024, 'the server gives the frames\' memory back: RSS ' + mb(m1.rss) + ' -> ' + mb(m2.rss) +
    ' after ' + FRAMES + ' x 10 MB (peak ' + mb(m2.hwm) + ')', failures);
  wsOwn.socket.destroy();
} finally {
  const e = await ui.stop();
  check(e && e.code === 0, 'phalanx ui exits 0 on SIGTERM (' + JSON.stringify(e) + ')', failures);
}
if (failures.length) {
  console.log(failures.length + ' check(s) failed');
  process.exit(1);
}
console.log('all security checks passed');
