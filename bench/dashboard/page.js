#!/usr/bin/env node
// A page held open on a dashboard while a benchmark runs: `ws` is a bare WebSocket client that
// takes every frame the server pushes (the protocol's cost without a browser's), `chromium` the
// real page in Debian's chromium (headless), drawing as a person's browser does.
// Usage: node page.js ws|chromium URL — runs until SIGTERM, then prints "page: N states in S s".
'use strict';
const path = require('path');
const modules = path.join(__dirname, '../../tests/browser/node_modules');
const [kind, url] = process.argv.slice(2);
const t0 = Date.now();
let states = 0;
let finish = async () => {};
process.on('SIGTERM', async () => {
  await finish();
  console.log('page: ' + states + ' states in ' + ((Date.now() - t0) / 1000).toFixed(1) + ' s');
  process.exit(0);
});
if (kind === 'ws') {
  const WebSocket = require(path.join(modules, 'ws'));
  const ws = new WebSocket(url.replace(/^http/, 'ws') + 'ws');
  // A frame may be a batch of the server's push tick: count the states in it.
  ws.on('message', (d) => { states += (String(d).match(/"type":"state"/g) || []).length; });
  ws.on('open', () => console.error('page: open'));
  ws.on('error', (e) => { console.error('page: ' + e.message); process.exit(1); });
  finish = async () => ws.close();
} else if (kind === 'chromium') {
  const playwright = require(path.join(modules, 'playwright-core'));
  (async () => {
    const browser = await playwright.chromium.launch({executablePath: '/usr/bin/chromium', headless: true, args: ['--no-sandbox']});
    const page = await browser.newPage({viewport: {width: 1280, height: 860}});
    await page.exposeFunction('bench_state', () => { ++states; });
    await page.addInitScript(() => {
      const Orig = window.WebSocket;
      window.WebSocket = function (...a) {
        const s = new Orig(...a);
        s.addEventListener('message', (e) => { for (const _ of e.data.matchAll(/"type":"state"/g)) window.bench_state(); });
        return s;
      };
      window.WebSocket.prototype = Orig.prototype;
      window.WebSocket.OPEN = Orig.OPEN;
    });
    await page.goto(url);
    finish = async () => browser.close();
    console.error('page: open');
  })().catch((e) => { console.error('page: ' + e.message); process.exit(1); });
} else {
  console.error('usage: node page.js ws|chromium URL');
  process.exit(2);
}
