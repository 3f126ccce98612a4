// The viewer's time from file to first frame (and the decode time in its worker) in headless
// Chromium, median of --runs page loads per file. build/web is served on 127.0.0.1 with the
// files given. Usage: node web/bench_viewer.mjs [--web build/web] [--runs 3] FILE.glb|.drc...
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { createRequire } from 'node:module';

const files = [];
const opt = { web: 'build/web', runs: '3' };
for (let i = 2; i < process.argv.length; ++i) {
  const a = process.argv[i];
  if (a.startsWith('--')) opt[a.slice(2)] = process.argv[++i];
  else files.push(path.resolve(a));
}
const web = path.resolve(opt.web);
const { chromium } = createRequire(path.join(web, 'package.json'))('playwright-core');
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  const given = files.find((f) => '/files/' + path.basename(f) === url);
  const file = given || path.join(web, path.normalize(url).replace(/^(\.\.[/\\])+/, ''));
  if (!file.startsWith(web) && !given) return res.writeHead(404).end();
  if (!fs.existsSync(file) || !fs.statSync(file).isFile()) return res.writeHead(404).end();
  res.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const browser = await chromium.launch({
  executablePath: process.env.HFDRACO_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
const median = (v) => v.slice().sort((a, b) => a - b)[v.length >> 1];
for (const file of files) {
  const frame = [], decode = [];
  let state = {};
  for (let r = 0; r < Number(opt.runs); ++r) {
    await page.goto(`http://127.0.0.1:${server.address().port}/viewer.html?url=/files/${path.basename(file)}`);
    await page.waitForFunction(() => ['ok', 'error'].includes(document.body.dataset.status), null, { timeout: 300000 });
    state = await page.evaluate(() => ({ ...document.body.dataset }));
    if (state.status !== 'ok') break;
    frame.push(Number(state.firstFrameMs));
    decode.push(Number(state.decodeMs));
  }
  if (state.status !== 'ok') console.log(`${path.basename(file)}: ${state.status} ${state.error}`);
  else console.log(`${path.basename(file)}: ${state.points} points, ${state.bytes} bytes; file to first frame median ` +
    `${median(frame).toFixed(0)} ms, decode in the worker ${median(decode).toFixed(0)} ms (${frame.length} loads)`);
}
await browser.close();
server.close();
