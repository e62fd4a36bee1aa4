import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
const srv = spawn('../../../build/server/throwmap-server', ['--port', '0', '--port-file', '/tmp/wt16srv/port2', '--data-dir', '/tmp/wt16srv/data2', '--static-dir', '../../../build/web-dist'], { stdio: 'ignore' });
try { fs.unlinkSync('/tmp/wt16srv/port2'); } catch {}
await new Promise((r) => setTimeout(r, 2500));
const port = fs.readFileSync('/tmp/wt16srv/port2', 'utf8').trim();
const b = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader'] });
const p = await b.newPage({ viewport: { width: 1440, height: 900 } });
p.on('console', (m) => console.log('console', m.type(), m.text()));
p.on('pageerror', (e) => console.log('pageerror', e.message, e.stack));
await p.goto(`http://127.0.0.1:${port}/${process.argv[2] ?? ''}`);
await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 }).catch(() => {});
console.log(await p.evaluate(() => { try { window.throwmap.viewer.frame(performance.now()); const v = window.throwmap.viewer; return 'ok ' + v.pending + JSON.stringify(v.lastInfo) + ' anim ' + v.animators.size + ' canvas ' + v.renderer.domElement.width + 'x' + v.renderer.domElement.height + ' ' + Object.keys(v).join(','); } catch (e) { return e.stack; } }));
console.log(await p.evaluate(() => JSON.stringify({ info: window.throwmap?.viewer.lastInfo, t: window.throwmap?.timings, cam: window.throwmap?.viewer.cameraState(), st: document.getElementById('status').textContent })));
await p.screenshot({ path: '/tmp/wt16-dbg.png' });
await b.close(); srv.kill();
