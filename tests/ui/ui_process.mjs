// Starts `phalanx ui --bus sim` for a test and hands back its URL, port and
// token (from --url-file); stop() sends SIGTERM and waits for the exit.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

export async function startUi(phalanx, outDir, extra = []) {
  fs.mkdirSync(outDir, { recursive: true });
  const urlFile = path.join(outDir, 'url.txt');
  fs.rmSync(urlFile, { force: true });
  const stateDir = path.join(outDir, 'sim-state');
  fs.rmSync(stateDir, { recursive: true, force: true });  // a fresh hand: what it stores is this run's
  const log = fs.openSync(path.join(outDir, 'ui.log'), 'w');
  const child = spawn(phalanx, ['ui', '--bus', 'sim', '--sim-state', stateDir, '--port', '0', '--url-file', urlFile, ...extra],
    { stdio: ['ignore', log, log] });
  let exited = null;
  child.on('exit', (code, signal) => { exited = { code, signal }; });
  const t0 = Date.now();
  while (!fs.existsSync(urlFile) || fs.readFileSync(urlFile, 'utf8').trim() === '') {
    if (exited) throw new Error('phalanx ui exited early: ' + JSON.stringify(exited) + '\n' + fs.readFileSync(path.join(outDir, 'ui.log'), 'utf8'));
    if (Date.now() - t0 > 30000) throw new Error('phalanx ui did not print its URL within 30 s');
    await new Promise((r) => setTimeout(r, 50));
  }
  const url = fs.readFileSync(urlFile, 'utf8').trim();
  const u = new URL(url);
  return {
    url, port: Number(u.port), token: u.searchParams.get('token'), stateDir, child,
    alive: () => exited === null,
    log: () => fs.readFileSync(path.join(outDir, 'ui.log'), 'utf8'),
    stop: async () => {
      if (exited) return exited;
      child.kill('SIGTERM');
      const t = Date.now();
      while (!exited && Date.now() - t < 10000) await new Promise((r) => setTimeout(r, 20));
      if (!exited) child.kill('SIGKILL');
      return exited;
    },
  };
}

export function check(cond, what, failures) {
  console.log((cond ? 'ok   ' : 'FAIL ') + what);
  if (!cond) failures.push(what);
}
