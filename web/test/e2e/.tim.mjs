import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
try { fs.unlinkSync('/tmp/wt16srv/port3'); } catch {}
const srv = spawn('../../../build/server/throwmap-server', ['--port', '0', '--port-file', '/tmp/wt16srv/port3', '--data-dir', '/tmp/wt16srv/data3', '--static-dir', '../../../build/web-dist'], { stdio: 'ignore' });
await new Promise((r) => setTimeout(r, 2500));
const port = fs.readFileSync('/tmp/wt16srv/port3', 'utf8').trim();
const b = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader'] });
const ctx = await b.newContext({ viewport: { width: 1440, height: 900 } });
const p = await ctx.newPage();
const cdp = await ctx.newCDPSession(p);
await cdp.send('Network.enable');
await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
if (process.argv[2] !== 'fast') await cdp.send('Network.emulateNetworkConditions', { offline: false, latency: 80, downloadThroughput: 5e6 / 8, uploadThroughput: 5e6 / 8 });
await p.goto(`http://127.0.0.1:${port}/`);
await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 });
console.log(await p.evaluate(() => JSON.stringify({ t: window.throwmap.timings, res: performance.getEntriesByType('resource').map((e) => [e.name.replace(/^.*\/\/[^/]+\//, ''), Math.round(e.startTime), Math.round(e.responseEnd)]) })));
await b.close(); srv.kill();
