// The page over an emulated SSH tunnel (5 Mbit/s, 80 ms), cold each time: when the robot's
// first pixels appear and when the page is ready, with gzip (the browser's default) and
// without (Accept-Encoding: identity, the baseline), plus the bytes on the wire. Medians
// of --runs loads each; the server is started here on a free loopback port.
//   node test/e2e/bench_tunnel.mjs --server PATH/throwmap-server --static DIR [--runs 5] [--out FILE.json]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { throttledLoad } from './throttle.mjs';

const arg = (name, fallback) => { const i = process.argv.indexOf(`--${name}`); return i >= 0 ? process.argv[i + 1] : fallback; };
const SERVER = arg('server', process.env.THROWMAP_SERVER);
const STATIC = path.resolve(arg('static', 'dist'));
const CHROMIUM = arg('chromium', process.env.CHROMIUM || '/usr/bin/chromium');
const RUNS = Math.max(1, Number(arg('runs', 5)));
const OUT = arg('out', '');
for (const [what, p] of [['server', SERVER], ['static dir', path.join(STATIC, 'index.html')], ['chromium', CHROMIUM]])
  if (!p || !fs.existsSync(p)) { console.error(`bench_tunnel: no ${what} at ${p}`); process.exit(1); }

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'throwmap-tunnel-'));
const portFile = path.join(tmp, 'port');
const server = spawn(SERVER, ['--port', '0', '--port-file', portFile, '--data-dir', path.join(tmp, 'data'), '--static-dir', STATIC, '--threads', '2'],
  { stdio: 'ignore' });
let browser = null;
try {
  const t0 = Date.now();
  while (!fs.existsSync(portFile) || !fs.readFileSync(portFile, 'utf8').trim()) {
    if (Date.now() - t0 > 30000 || server.exitCode !== null) throw new Error('the server did not start');
    await new Promise((r) => setTimeout(r, 100));
  }
  const base = `http://127.0.0.1:${fs.readFileSync(portFile, 'utf8').trim()}/`;
  browser = await chromium.launch({ executablePath: CHROMIUM, headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking', '--no-first-run'] });
  // One unmeasured load warms the server's gzip caches (each buffer is compressed once).
  await throttledLoad(browser, base, { viewport: { width: 1440, height: 900 }, link: { latency: 0, downloadThroughput: -1, uploadThroughput: -1 } });
  const median = (xs) => { const v = xs.filter((x) => x !== null).sort((a, b) => a - b); return v.length ? v[(v.length - 1) >> 1] : null; };
  const out = { runs: RUNS, date: new Date().toISOString(), load_average: os.loadavg().map((x) => +x.toFixed(2)), modes: {} };
  for (const mode of ['gzip', 'identity']) {
    const reports = [];
    for (let i = 0; i < RUNS; ++i)
      reports.push(await throttledLoad(browser, base, { viewport: { width: 1440, height: 900 }, acceptEncoding: mode === 'identity' ? 'identity' : undefined }));
    const m = (k) => median(reports.map((r) => r[k]));
    out.modes[mode] = {
      robot_pixels_ms: m('robot_pixels_ms'), ready_ms: m('ready_ms'),
      robot_pixels_all: reports.map((r) => r.robot_pixels_ms && Math.round(r.robot_pixels_ms)), ready_all: reports.map((r) => Math.round(r.ready_ms)),
      bytes_robot_meshes: reports[0].bytes_robot_meshes, bytes_page: reports[0].bytes_page, bytes_all: reports[0].bytes_all,
    };
    console.log(`${mode}: robot pixels ${Math.round(m('robot_pixels_ms'))} ms, ready ${Math.round(m('ready_ms'))} ms (medians of ${RUNS}); ` +
      `robot meshes ${reports[0].bytes_robot_meshes.transfer} B on the wire, page ${reports[0].bytes_page.transfer} B`);
  }
  if (OUT) fs.writeFileSync(OUT, JSON.stringify(out, null, 1));
} finally {
  await browser?.close();
  server.kill('SIGTERM');
  fs.rmSync(tmp, { recursive: true, force: true });
}
