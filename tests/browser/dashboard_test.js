#!/usr/bin/env node
// Browser test of the dashboard page against a fake dashboard server written here in node: it
// serves the page's static files and speaks the page's WebSocket protocol (docs/dashboard.md), so
// the page is checked on its own, in Debian's chromium driven by playwright-core.
// Usage: node dashboard_test.js --www DIR [--screenshots DIR] [--chromium PATH]
// Prints one line per check and a closing "N passed, N failed"; exits 1 on any failure.
'use strict';

const fs = require('fs');
const http = require('http');
const path = require('path');

function arg(name, fallback) {
  const i = process.argv.indexOf('--' + name);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}
const www = path.resolve(arg('www', path.join(__dirname, '../../services/dashboard/www')));
const shots = arg('screenshots', null);
const chromium_path = arg('chromium', '/usr/bin/chromium');

let playwright, WebSocketServer;
try {
  playwright = require('playwright-core');
  ({WebSocketServer} = require('ws'));
} catch (e) {
  console.error('dashboard_test: node packages missing (run scripts/install-deps.sh): ' + e.message);
  console.log('0 passed, 1 failed');
  process.exit(1);
}

const deg = Math.PI / 180;
// A rudder limit below the slider's default ±35°, so the check can tell the page applied it.
const ship_rudder_max_deg = 30;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---------- the fake server ----------
const types = {'.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.png': 'image/png', '.svg': 'image/svg+xml'};
function serve_static(req, res) {
  const url = new URL(req.url, 'http://127.0.0.1');
  const rel = url.pathname === '/' ? 'index.html' : decodeURIComponent(url.pathname).replace(/^\/+/, '');
  const file = path.resolve(www, rel);
  if (!file.startsWith(www + path.sep) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    res.writeHead(404); res.end('not found'); return;
  }
  res.writeHead(200, {'Content-Type': types[path.extname(file)] || 'application/octet-stream'});
  fs.createReadStream(file).pipe(res);
}

// The fake run log: what `runs` answers (newest last, as the server sends it) and the runs a
// `replay` can load.
let hello_log = 'fake-harbour.db'; // hello.log for the next page to connect (null: no log)
const fake_runs = [
  {vessel: 'boat1', run_id: 1, condition: 'waves', mode: 'realtime', commander: 'dashboard', outcome: 'DOCKED', time_s: 39.9,
    steps: 400, complete: true, source: 'simulation', x0: 10, y0: 0, psi0: 0.35, goal_x: 75, goal_y: 35, goal_psi: 0.26},
  {vessel: 'boat1', run_id: 2, condition: 'calm', mode: 'lockstep', commander: 'campaign', outcome: 'TIMEOUT', time_s: 600.04,
    steps: 6000, complete: false, source: 'simulation', x0: 0, y0: 0, psi0: 0, goal_x: 75, goal_y: 35, goal_psi: 0.26},
  {vessel: 'boat2', run_id: 7, condition: 'calm', mode: 'realtime', commander: 'dashboard', outcome: null, time_s: null,
    steps: null, complete: null, source: null, x0: 40, y0: 20, psi0: 0, goal_x: null, goal_y: null, goal_psi: null},
];
const replay_waves = {model: 'regular', direction_rad: 3.40, amplitude_m: 0.1, wavelength_m: 4.7, hs_m: 0.2, tp_s: 1.74};
// A logged turn: 400 samples 0.1 s apart at 1.5 m/s, the heading rising 0.04 rad/s from 20°; no
// command logged for the first 5 samples.
function fake_replay(vessel, run_id) {
  const r = {type: 'replay', vessel, run_id, condition: 'waves', outcome: 'DOCKED',
    goal: {x: 75, y: 35, psi: 0.26, tolerance: 0.05}, waves: replay_waves, decimated: 1,
    t: [], x: [], y: [], psi: [], u: [], v: [], r: [], rudder: [], rpm: []};
  let x = 10, y = 0, psi = 0.35;
  for (let i = 0; i < 400; i += 1) {
    r.t.push(+(0.1 * i).toFixed(1)); r.x.push(x); r.y.push(y); r.psi.push(psi);
    r.u.push(1.5); r.v.push(0); r.r.push(0.04);
    r.rudder.push(i < 5 ? null : -0.15); r.rpm.push(i < 5 ? null : 800);
    x += 0.1 * 1.5 * Math.cos(psi); y += 0.1 * 1.5 * Math.sin(psi); psi += 0.1 * 0.04;
  }
  return r;
}
const replay_sample = fake_replay('boat1', 1);

const received = []; // every message a page sent: {client, msg, at_ms}
const clients = [];
const server = http.createServer(serve_static);
const wss = new WebSocketServer({noServer: true});
server.on('upgrade', (req, socket, head) => {
  if (new URL(req.url, 'http://127.0.0.1').pathname !== '/ws') { socket.destroy(); return; }
  wss.handleUpgrade(req, socket, head, (ws) => {
    const id = clients.length;
    clients.push(ws);
    const log = hello_log;
    ws.on('message', (data) => {
      let msg;
      try { msg = JSON.parse(String(data)); } catch (e) { msg = {type: 'unparsable', text: String(data)}; }
      received.push({client: id, msg, at_ms: Date.now()});
      // The log's answers, to the asking page only (as the real server).
      if (msg.type === 'runs') {
        ws.send(JSON.stringify(log === null ? {type: 'error', what: 'no log: start the dashboard with --db FILE', refused: 1} :
          {type: 'runs', log, runs: fake_runs}));
      } else if (msg.type === 'replay') {
        const known = log !== null && fake_runs.some((r) => r.vessel === msg.vessel && r.run_id === msg.run_id);
        ws.send(JSON.stringify(known ? fake_replay(msg.vessel, msg.run_id) :
          {type: 'error', what: 'no run ' + msg.vessel + '/' + msg.run_id + ' in the log', refused: 1}));
      }
    });
    ws.send(JSON.stringify({type: 'hello', vessels: ['boat1'], log,
      ship: {length_m: 9.45, beam_m: 2.5, rudder_max_rad: ship_rudder_max_deg * deg, rpm_min: 0, rpm_max: 2000}}));
    ws.send(JSON.stringify({type: 'goal', vessel: 'boat1', x: 75, y: 35, psi: 15 * deg, tolerance: 0.05}));
  });
});
function broadcast(msg) {
  const text = JSON.stringify(msg);
  for (const ws of clients) if (ws.readyState === 1) ws.send(text);
}

// A boat on a gentle turn towards the berth, pushed at 20 Hz while `feed` runs.
const boat = {step: 0, t: 0, x: 10, y: 0, psi: 20 * deg};
let feed = null;
function start_feed() {
  feed = setInterval(() => {
    boat.step += 1; boat.t += 0.05;
    boat.x += 0.05 * 3 * Math.cos(boat.psi); boat.y += 0.05 * 3 * Math.sin(boat.psi);
    boat.psi += 0.05 * 0.01;
    broadcast({type: 'state', vessel: 'boat1', run_id: 1, step: boat.step, t: boat.t, x: boat.x, y: boat.y, psi: boat.psi,
      u: 3, v: 0, r: 0.01, valid: 3, source: 'simulation', age_s: 0.05});
  }, 50);
}

// ---------- checks ----------
let passed = 0, failed = 0;
async function check(name, fn) {
  try {
    const detail = await fn();
    passed += 1; console.log('PASS ' + name + (typeof detail === 'string' ? ' (' + detail + ')' : ''));
  } catch (e) {
    failed += 1; console.log('FAIL ' + name + ': ' + (e && e.message ? e.message : e));
  }
}
function expect(cond, what) { if (!cond) throw new Error(what); }
async function until(what, fn, timeout_ms = 5000) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeout_ms) {
    last = await fn();
    if (last) return last;
    await sleep(50);
  }
  throw new Error('timed out waiting for ' + what + ' (last: ' + JSON.stringify(last) + ')');
}
const sent = (client, type) => received.filter((r) => r.client === client && r.msg.type === type);

let browser = null;
async function main() {
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const base = 'http://127.0.0.1:' + server.address().port + '/';
  browser = await playwright.chromium.launch({
    executablePath: chromium_path,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const context = await browser.newContext({viewport: {width: 1280, height: 860}});
  const page = await context.newPage();
  const page_errors = [];
  page.on('pageerror', (e) => page_errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') page_errors.push(m.text()); });
  // Only loopback: any other request is a fetch from elsewhere, which the page must not make.
  const foreign = [];
  await context.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if (u.hostname !== '127.0.0.1') { foreign.push(u.href); route.abort(); } else route.continue();
  });
  await page.goto(base);

  await check('page connects, lists the vessel and takes the ship limits from hello', async () => {
    await until('connected', () => page.locator('#conn').getAttribute('data-state').then((s) => s === 'open'));
    await until('boat1 in the vessel menu', () => page.locator('#vessel option[value=boat1]').count());
    const max = Number(await page.locator('#rudder').getAttribute('max'));
    expect(max === ship_rudder_max_deg && Number(await page.locator('#rudder').getAttribute('min')) === -ship_rudder_max_deg,
      `rudder slider to ${max}°, the ship's limit is ${ship_rudder_max_deg}°`);
  });

  start_feed();
  await check('map draws the boat moving as states arrive', async () => {
    const map = page.locator('#map');
    await until('a first drawn state', () => map.getAttribute('data-boat-x'));
    const a = {x: Number(await map.getAttribute('data-boat-x')), px: Number(await map.getAttribute('data-boat-px')),
      py: Number(await map.getAttribute('data-boat-py'))};
    const img_a = await page.evaluate(() => document.getElementById('map').toDataURL());
    await sleep(1000);
    const b = {x: Number(await map.getAttribute('data-boat-x')), px: Number(await map.getAttribute('data-boat-px')),
      py: Number(await map.getAttribute('data-boat-py'))};
    expect(b.x > a.x + 1.5, `boat x went ${a.x} → ${b.x} m, expected about +2.8 m in 1 s`);
    // North is up: a boat going north-north-east moves up the screen and a little to the right.
    expect(b.py < a.py - 2 && b.px > a.px, `screen position went (${a.px}, ${a.py}) → (${b.px}, ${b.py})`);
    const img_b = await page.evaluate(() => document.getElementById('map').toDataURL());
    expect(img_a !== img_b, 'the map canvas did not change');
    // The hull is painted where the page says the boat is: an opaque pixel in the boat colour.
    const pixel = await page.evaluate(([px, py]) => {
      const c = document.getElementById('map'), d = window.devicePixelRatio || 1;
      return Array.from(c.getContext('2d').getImageData(Math.round(px * d), Math.round(py * d), 1, 1).data);
    }, [b.px, b.py]);
    expect(pixel[3] === 255 && pixel[0] > 150 && pixel[2] < 120, 'no boat-coloured pixel at the boat: ' + pixel);
    expect(Number(await map.getAttribute('data-trail')) >= 20, 'trail too short');
    return `x ${a.x} → ${b.x} m, screen (${a.px}, ${a.py}) → (${b.px}, ${b.py}) px`;
  });

  await check('take-over to manual is sent and manual commands stream at 10 Hz', async () => {
    await page.getByLabel('Manual control').check();
    await until('takeover message', () => sent(0, 'takeover').find((r) => r.msg.mode === 'manual' && r.msg.vessel === 'boat1'));
    const n0 = sent(0, 'manual').length;
    await sleep(2000);
    const rate = (sent(0, 'manual').length - n0) / 2;
    expect(rate >= 8 && rate <= 13, `manual messages at ${rate} Hz, expected 10`);
    return `${rate} Hz over 2 s`;
  });

  await check('dragging the rudder slider sends the dragged value', async () => {
    const box = await page.locator('#rudder').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.8, box.y + box.height / 2, {steps: 8});
    await page.mouse.up();
    const value_deg = Number(await page.locator('#rudder').inputValue());
    // 80 % of a ±30° slider is +18°; the thumb's own width makes it a little less.
    expect(value_deg > 10 && value_deg < 24, `slider at ${value_deg}° after dragging to 80 %`);
    const got = await until('a manual message with the dragged rudder', () =>
      sent(0, 'manual').reverse().find((r) => Math.abs(r.msg.rudder - value_deg * deg) < 1e-9));
    expect(got.msg.vessel === 'boat1' && got.msg.rpm === Number(await page.locator('#rpm').inputValue()), 'rpm or vessel wrong');
    expect((await page.locator('#rudder-out').textContent()).includes(value_deg.toFixed(1)), 'label does not show the value');
    return `slider ${value_deg}°, sent ${got.msg.rudder.toFixed(4)} rad`;
  });

  await check('keyboard arrows move the sliders', async () => {
    const before = Number(await page.locator('#rudder').inputValue());
    await page.locator('#rudder').focus();
    await page.keyboard.press('ArrowRight'); await page.keyboard.press('ArrowRight');
    const after = Number(await page.locator('#rudder').inputValue());
    expect(Math.abs(after - (before + 1.0)) < 1e-9, `focused slider ${before} → ${after}, expected +1.0 (two 0.5° steps)`);
    // With the map focused the arrows steer too: Up raises rpm by 50, Left takes 1° of rudder.
    await page.locator('#map').focus();
    const rpm0 = Number(await page.locator('#rpm').inputValue());
    await page.keyboard.press('ArrowUp'); await page.keyboard.press('ArrowLeft');
    const rpm1 = Number(await page.locator('#rpm').inputValue());
    const rud1 = Number(await page.locator('#rudder').inputValue());
    expect(rpm1 === rpm0 + 50 && Math.abs(rud1 - (after - 1)) < 1e-9, `map keys: rpm ${rpm0} → ${rpm1}, rudder ${after} → ${rud1}`);
    await until('the keyed values on the wire', () =>
      sent(0, 'manual').find((r) => r.msg.rpm === rpm1 && Math.abs(r.msg.rudder - rud1 * deg) < 1e-9));
  });

  const page2 = await context.newPage();
  page2.on('pageerror', (e) => page_errors.push('page 2: ' + e));
  await page2.goto(base);
  await check("a second page's sliders follow the server's manual message", async () => {
    await until('page 2 connected', () => page2.locator('#conn').getAttribute('data-state').then((s) => s === 'open'));
    await until('page 2 knows boat1', () => page2.locator('#vessel option[value=boat1]').count());
    broadcast({type: 'manual', vessel: 'boat1', rudder: 0.2, rpm: 800, active: true, mode: 'manual'});
    await until('page 2 rudder at 0.2 rad', async () => Math.abs(Number(await page2.locator('#rudder').inputValue()) - 11.5) < 0.26);
    expect(Number(await page2.locator('#rpm').inputValue()) === 800, 'page 2 rpm not 800');
    expect(await page2.getByLabel('Manual control').isChecked(), 'page 2 does not show manual control');
    // Watching is not steering: page 2 sends no manual commands of its own.
    await sleep(400);
    expect(sent(1, 'manual').length === 0, 'page 2 echoed manual commands');
    // Handing back to the ANN elsewhere shows on page 1 and stops its stream (else its next
    // command would take the boat back).
    broadcast({type: 'manual', vessel: 'boat1', rudder: 0.2, rpm: 0, active: false, mode: 'ann'});
    await until('page 1 shows the ANN in command', () => page.getByLabel('Hand back to the ANN').isChecked());
    await sleep(300);
    const n = sent(0, 'manual').length;
    await sleep(500);
    expect(sent(0, 'manual').length === n, 'page 1 kept streaming after the hand-back');
    // Page 1's person takes over again for the checks that follow.
    await page.getByLabel('Manual control').check();
    await until('page 1 streaming again', async () => sent(0, 'manual').length > n + 2);
  });
  // A page in the background gets no animation frames: bring the first one back to the front.
  await page.bringToFront();

  await check('a stale vessel is greyed with its data age', async () => {
    broadcast({type: 'state', vessel: 'boat2', run_id: 7, step: 1, t: 3, x: 40, y: 20, psi: 0, u: 0, v: 0, r: 0, valid: 3,
      source: 'navigation', age_s: 4.0});
    const li2 = page.locator('#vessels li[data-vessel=boat2]');
    await until('boat2 listed', () => li2.count());
    await until('boat2 stale', async () => (await li2.getAttribute('data-stale')) === 'true');
    const age = Number(await li2.getAttribute('data-age'));
    expect(age >= 4.0 && age < 10, `boat2 age ${age} s, expected 4 s plus the time since`);
    expect(/age [4-9]\.\d s/.test(await li2.textContent()), 'age not shown: ' + (await li2.textContent()));
    const li1 = page.locator('#vessels li[data-vessel=boat1]');
    expect((await li1.getAttribute('data-stale')) === 'false', 'the fed boat1 shows stale');
  });

  await check('the command time series fill from command messages, batched as the server pushes them', async () => {
    const plot = page.locator('#plot-rudder');
    // A new run starts the plots afresh, its clock from 0: run 0's sample goes.
    broadcast({type: 'command', vessel: 'boat1', run_id: 0, rudder: 0, rpm: 300, source: 'manual', shadow: false, t: 50});
    broadcast({type: 'command', vessel: 'boat1', run_id: 1, rudder: 0, rpm: 300, source: 'ann', shadow: true, t: 0.1});
    await until('run 1 alone in the plots', async () =>
      (await plot.getAttribute('data-samples-ann')) === '1' && (await plot.getAttribute('data-samples-manual')) === '0');
    // As the server pushes them: one batch frame per tick. What is not a message in a batch, and
    // a batch inside a batch, is ignored (else the counts below would be off).
    for (let k = 0; k < 40; k += 1) {
      const t = boat.t + k * 0.1;
      broadcast({type: 'batch', messages: [
        {type: 'command', vessel: 'boat1', run_id: 1, rudder: 0.2, rpm: 800, source: 'manual', shadow: false, t},
        null, 7, [{type: 'command'}],
        {type: 'command', vessel: 'boat1', run_id: 1, rudder: 0.25 * Math.sin(t), rpm: 600, source: 'ann', shadow: true, t},
        {type: 'batch', messages: [{type: 'command', vessel: 'boat1', run_id: 1, rudder: 0, rpm: 1, source: 'pilot', shadow: true, t}]},
        {type: 'command', vessel: 'boat1', run_id: 1, rudder: -0.1, rpm: 500, source: 'pilot', shadow: true, t}]});
    }
    broadcast({type: 'batch', messages: 'none'});
    await until('40 samples of each source (and the ANN\'s first)', async () =>
      (await plot.getAttribute('data-samples-manual')) === '40' && (await plot.getAttribute('data-samples-ann')) === '41' &&
      (await plot.getAttribute('data-samples-pilot')) === '40');
    // Something is drawn in the ANN's colour, not just counted.
    const coloured = await page.evaluate(() => {
      const c = document.getElementById('plot-rpm'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 200 && d[i + 2] > 140 && d[i] < 90) n += 1;
      return n;
    });
    expect(coloured > 50, `only ${coloured} ANN-coloured pixels on the rpm plot`);

    return `${coloured} ANN-coloured pixels`;
  });

  await check('docking status and a DOCKED event', async () => {
    const dist = await page.locator('#st-dist').textContent();
    const expect_d = Math.hypot(boat.x - 75, boat.y - 35);
    expect(Math.abs(parseFloat(dist) - expect_d) < 2, `distance ${dist}, fake boat at ${expect_d.toFixed(1)} m`);
    broadcast({type: 'event', vessel: 'boat1', run_id: 1, kind: 'STARTED', t: 0, reason: ''});
    await sleep(200);
    expect((await page.locator('#st-outcome').textContent()) === 'running', 'STARTED is not an outcome');
    broadcast({type: 'event', vessel: 'boat1', run_id: 1, kind: 'DOCKED', t: 61.5, reason: 'within tolerance'});
    await until('DOCKED shown', async () => (await page.locator('#st-outcome').getAttribute('data-kind')) === 'DOCKED');
  });

  await check('start and stop send the chosen initial state', async () => {
    await page.getByLabel('Initial x north in metres').fill('5');
    await page.getByLabel('Initial y east in metres').fill('-3');
    await page.getByLabel('Initial heading in degrees from north towards east').fill('30');
    await page.getByLabel('Sea condition').selectOption('waves');
    await page.locator('#start-warp').fill('5');
    await page.getByRole('button', {name: 'Start a run from this state'}).click();
    const s = await until('start message', () => sent(0, 'start')[0]);
    expect(s.msg.x === 5 && s.msg.y === -3 && Math.abs(s.msg.psi - 30 * deg) < 1e-12 && s.msg.condition === 'waves' &&
      s.msg.vessel === 'boat1' && s.msg.warp === 5, 'start message ' + JSON.stringify(s.msg));
    // A warp outside 0.1..100 is not sent.
    await page.locator('#start-warp').fill('500');
    await page.getByRole('button', {name: 'Start a run from this state'}).click();
    await sleep(150);
    expect(sent(0, 'start').length === 1 && /warp/.test(await page.locator('#error').textContent()), 'warp 500 was sent');
    await page.locator('#start-warp').fill('1');
    await page.getByRole('button', {name: 'Stop the run'}).click();
    await until('stop message', () => sent(0, 'stop').find((r) => r.msg.vessel === 'boat1'));
  });

  await check('reset sends reset for the selected vessel and stops the manual stream', async () => {
    await page.getByLabel('Manual control').check();
    await until('page 1 streaming', async () => { const n = sent(0, 'manual').length; await sleep(250); return sent(0, 'manual').length > n; });
    await page.locator('#reset').click();
    const r = await until('reset message', () => sent(0, 'reset')[0]);
    expect(r.msg.vessel === 'boat1' && Object.keys(r.msg).length === 2, 'reset message ' + JSON.stringify(r.msg));
    await sleep(200);
    const n = sent(0, 'manual').length;
    await sleep(400);
    expect(sent(0, 'manual').length === n, 'manual commands still stream after reset');
    expect(Number(await page.locator('#rudder').inputValue()) === 0 && Number(await page.locator('#rpm').inputValue()) === 0,
      'sliders not back to 0');
  });

  // Pixels of the waves' colour in the map's top-left corner, split by which side of the arrow's
  // centre (32, 30) CSS px they lie along the screen direction of `dir` (sin dir, −cos dir): the
  // arrow head is on the side the waves travel to.
  const wave_pixels = (dir) => page.evaluate((dir) => {
    const c = document.getElementById('map'), d = window.devicePixelRatio || 1;
    const w = Math.round(56 * d), h = Math.round(60 * d);
    const px = c.getContext('2d').getImageData(0, 0, w, h).data;
    let n = 0, head = 0, tail = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (px[i + 3] > 200 && px[i] < 60 && px[i + 1] > 90 && px[i + 1] < 160 && px[i + 2] > 100 && px[i + 2] < 170) {
        n += 1;
        const along = ((i / 4) % w / d - 32) * Math.sin(dir) - (Math.floor(i / 4 / w) / d - 30) * Math.cos(dir);
        if (along > 5) head += 1; else if (along < -5) tail += 1;
      }
    }
    return {n, head, tail};
  }, dir);
  await check('a run with waves draws the waves arrow the way they travel; calm removes it', async () => {
    const map = page.locator('#map');
    const cases = [[3.40, '194.8'], [0, '0.0'], [Math.PI / 2, '90.0'], [-0.5, '331.4'], [2 * Math.PI - 1e-6, '0.0']];
    const got = [];
    for (const [dir, want] of cases) {
      broadcast({type: 'run', vessel: 'boat1', run_id: 1, condition: 'waves', mode: 'realtime', warp: 1, x0: 0, y0: 0, psi0: 0,
        commander: 'dashboard', waves: {model: dir === 0 ? 'irregular' : 'regular', direction_rad: dir, amplitude_m: 0.1,
          wavelength_m: 4.7, hs_m: 0.2, tp_s: 1.74}});
      await until(`data-wave-dir ${want}`, async () => (await map.getAttribute('data-wave-dir')) === want);
      await sleep(100);
      const p = await wave_pixels(dir);
      expect(p.n > 40 && p.head > 1.5 * p.tail, `waves towards ${want}°: ${p.n} arrow pixels, ${p.head} on the head's side, ${p.tail} on the tail's`);
      got.push(`${want}° (${p.head}/${p.tail} px)`);
      // An irregular sea is labelled with its significant height.
      if (dir === 0) {
        const info = await page.locator('#run-info').textContent();
        expect(info.includes('waves towards 0°, Hs 0.20 m'), 'run info: ' + info);
      }
    }
    expect((await page.locator('#run-info').textContent()).startsWith('Run 1: waves towards 0°, a 0.10 m, realtime, warp 1'), 'run info: ' +
      (await page.locator('#run-info').textContent()));
    broadcast({type: 'run', vessel: 'boat1', run_id: 1, condition: 'calm', mode: 'realtime', warp: 1, x0: 0, y0: 0, psi0: 0,
      commander: 'dashboard', waves: null});
    await until('no data-wave-dir in calm water', async () => (await map.getAttribute('data-wave-dir')) === null);
    await sleep(100);
    const p = await wave_pixels(0);
    expect(p.n === 0, `${p.n} arrow-coloured pixels left in calm water`);
    return got.join(', ');
  });

  await check('hello.log: runs asked for on connect, after LOGGED and on Refresh; the table fills', async () => {
    await until('runs sent on connect', () => sent(0, 'runs').length === 1);
    const rows = page.locator('#runs-table tbody tr');
    await until('3 rows', async () => (await rows.count()) === 3);
    const table = await page.evaluate(() => [...document.querySelectorAll('#runs-table tbody tr')].map((tr) =>
      ({vessel: tr.dataset.vessel, run: tr.dataset.run, cells: [...tr.cells].map((td) => td.textContent)})));
    // Newest first: the server sends the newest last.
    expect(table.map((r) => r.vessel + '/' + r.run).join(' ') === 'boat2/7 boat1/2 boat1/1', 'row order ' + JSON.stringify(table));
    const want = {
      'boat1/1': ['boat1', '1', 'waves', 'realtime', 'DOCKED', '39.9', '400', '✓', 'Replay'],
      'boat1/2': ['boat1', '2', 'calm', 'lockstep', 'TIMEOUT', '600.0', '6000', '✗', 'Replay'],
      'boat2/7': ['boat2', '7', 'calm', 'realtime', '–', '–', '–', '–', 'Replay'],
    };
    for (const r of table) {
      expect(JSON.stringify(r.cells) === JSON.stringify(want[r.vessel + '/' + r.run]), 'row ' + JSON.stringify(r));
    }
    expect(await page.locator('#runs-table tr[data-vessel=boat1][data-run="1"] button.replay-btn').isEnabled(), 'Replay disabled');
    expect((await page.locator('#runs-status').textContent()).includes('fake-harbour.db'), 'status without the log');
    broadcast({type: 'event', vessel: 'boat1', run_id: 1, kind: 'LOGGED', t: 39.9, step: 400, origin: 'logger', reason: ''});
    await until('runs sent after LOGGED', () => sent(0, 'runs').length === 2);
    // A burst of LOGGED (a campaign) is one more request a second later, not one each.
    for (let k = 2; k <= 6; k += 1) broadcast({type: 'event', vessel: 'boat1', run_id: k, kind: 'LOGGED', t: 1, step: 10, origin: 'logger', reason: ''});
    await until('one runs request after the burst', () => sent(0, 'runs').length === 3, 3000);
    await sleep(300);
    expect(sent(0, 'runs').length === 3, `${sent(0, 'runs').length - 2} runs requests after 5 LOGGED events`);
    expect((await page.locator('#st-outcome').getAttribute('data-kind')) !== 'LOGGED', 'LOGGED shown as an outcome');
    await page.locator('#runs-refresh').click();
    await until('runs sent on Refresh', () => sent(0, 'runs').length === 4);
    return table.map((r) => r.cells.slice(0, 8).join(' ')).join('; ');
  });

  await check('hello.log null: the runs panel says "no log" and its buttons are disabled', async () => {
    hello_log = null;
    const id = clients.length;
    const p3 = await context.newPage();
    try {
      p3.on('pageerror', (e) => page_errors.push('page 3: ' + e));
      await p3.goto(base);
      await until('page 3 connected', () => p3.locator('#conn').getAttribute('data-state').then((st) => st === 'open'));
      const status = await until('no log text', async () => {
        const t = await p3.locator('#runs-status').textContent();
        return t.includes('no log (start the dashboard with --db FILE)') && t;
      });
      expect(await p3.locator('#runs-refresh').isDisabled(), 'Refresh enabled without a log');
      await sleep(300);
      expect(clients.length > id && sent(id, 'runs').length === 0, 'runs asked for without a log');
      return status;
    } finally {
      hello_log = 'fake-harbour.db';
      await p3.close();
      await page.bringToFront();
    }
  });

  // The replay as drawn: index, pose and canvas position from the map's data attributes.
  const replay_read = () => page.evaluate(() => {
    const d = document.getElementById('map').dataset;
    return {index: Number(d.replayIndex), x: Number(d.replayX), y: Number(d.replayY), psi: Number(d.replayPsi),
      px: Number(d.replayPx), py: Number(d.replayPy), now_ms: performance.now(), has: d.replayIndex !== undefined};
  });
  const n_replay = replay_sample.t.length;
  await check('Replay asks for the run and its answer enters replay mode', async () => {
    await page.locator('#runs-table tr[data-vessel=boat1][data-run="1"] button.replay-btn').click();
    const m = await until('replay message', () => sent(0, 'replay')[0]);
    expect(m.msg.vessel === 'boat1' && m.msg.run_id === 1 && Object.keys(m.msg).length === 3, 'replay message ' + JSON.stringify(m.msg));
    await until('replay mode', async () => (await page.locator('body').getAttribute('data-replay')) === 'on');
    expect(await page.locator('#replay-controls').isVisible(), 'replay controls hidden');
    expect(Number(await page.locator('#replay-seek').getAttribute('max')) === n_replay - 1, 'seek range not 0..n-1');
    expect((await page.locator('#replay-time').textContent()) === 't = 0.0 s / 39.9 s', 'time ' + (await page.locator('#replay-time').textContent()));
    expect((await page.locator('#replay-speed').inputValue()) === '1', 'speed not 1');
    expect((await page.locator('#replay-play').textContent()) === 'Play' &&
      (await page.locator('#replay-play').getAttribute('aria-pressed')) === 'false', 'play button not at Play');
    await sleep(100);
    const a = await replay_read();
    expect(a.index === 0 && Math.abs(a.x - replay_sample.x[0]) < 1e-3 && Math.abs(a.y - replay_sample.y[0]) < 1e-3 &&
      Math.abs(a.psi - replay_sample.psi[0]) < 1e-4, 'replay at ' + JSON.stringify(a));
    // The replay boat is painted where the page says, in the replay colour (purple).
    const pixel = await page.evaluate(([px, py]) => {
      const c = document.getElementById('map'), d = window.devicePixelRatio || 1;
      return Array.from(c.getContext('2d').getImageData(Math.round(px * d), Math.round(py * d), 1, 1).data);
    }, [a.px, a.py]);
    expect(pixel[3] === 255 && pixel[0] > 110 && pixel[1] < 100 && pixel[2] > 140, 'no replay-coloured pixel at the boat: ' + pixel);
    expect((await page.locator('#map').getAttribute('data-wave-dir')) === '194.8', 'the replay\'s waves not shown');
    const d0 = Math.hypot(replay_sample.x[0] - 75, replay_sample.y[0] - 35);
    expect(Math.abs(parseFloat(await page.locator('#st-dist').textContent()) - d0) < 0.06, 'distance not the replay\'s');
    expect((await page.locator('#st-outcome').textContent()).startsWith('DOCKED'), 'outcome not the logged one');
    expect((await page.locator('#runs-table tr[data-vessel=boat1][data-run="1"]').getAttribute('aria-current')) === 'true',
      'replayed row not marked');
    return `boat at (${a.x}, ${a.y}) m, drawn at (${a.px}, ${a.py}) px`;
  });

  await check('seeking and stepping move the replayed sample', async () => {
    await page.locator('#replay-seek').focus();
    await page.keyboard.press('End');
    await until('last sample', async () => (await replay_read()).index === n_replay - 1);
    const a = await replay_read(), last = n_replay - 1;
    expect(Math.abs(a.x - replay_sample.x[last]) < 1e-3 && Math.abs(a.y - replay_sample.y[last]) < 1e-3 &&
      Math.abs(a.psi - replay_sample.psi[last]) < 1e-4, `at (${a.x}, ${a.y}), the last sample is (${replay_sample.x[last]}, ${replay_sample.y[last]})`);
    expect((await page.locator('#replay-time').textContent()) === 't = 39.9 s / 39.9 s', 'time at the end');
    expect((await page.locator('#st-time').textContent()) === '39.9 s', 'elapsed not the sample\'s');
    await page.keyboard.press('ArrowLeft');
    await until('one back by arrow', async () => (await replay_read()).index === last - 1);
    await page.locator('#map').focus();
    await page.keyboard.press(',');
    await until('one back by ,', async () => (await replay_read()).index === last - 2);
    await page.keyboard.press('.');
    await until('one on by .', async () => (await replay_read()).index === last - 1);
    // The logged commands up to the sample are on the plots: the whole run so far, under 60 s.
    const logged = Number(await page.locator('#plot-rudder').getAttribute('data-samples-logged'));
    expect(logged === last, `${logged} logged samples plotted, expected samples 0..${last - 1}`);
    return `last sample (${a.x}, ${a.y}) m`;
  });

  await check('Play at 10× advances the replay about 100 samples a second and stops at the end', async () => {
    await page.locator('#replay-speed').selectOption('10');
    await page.locator('#replay-seek').focus();
    await page.keyboard.press('Home');
    await until('first sample', async () => (await replay_read()).index === 0);
    await page.locator('#replay-play').click();
    expect((await page.locator('#replay-play').getAttribute('aria-pressed')) === 'true' &&
      (await page.locator('#replay-play').textContent()) === 'Pause', 'play button not at Pause');
    await sleep(200);
    const a = await replay_read();
    await sleep(1000);
    const b = await replay_read();
    // 10 logged seconds per wall second at 0.1 s per sample.
    const rate = (b.index - a.index) / ((b.now_ms - a.now_ms) / 1000);
    expect(rate > 60 && rate < 140, `replay advanced ${b.index - a.index} samples in ${(b.now_ms - a.now_ms).toFixed(0)} ms, ${rate.toFixed(0)} a second`);
    await page.locator('#replay-play').click();
    const c = await replay_read();
    await sleep(300);
    expect((await replay_read()).index === c.index && (await page.locator('#replay-play').getAttribute('aria-pressed')) === 'false',
      'Pause did not stop it');
    // Space on the map plays and pauses too.
    await page.locator('#map').focus();
    await page.keyboard.press(' ');
    await until('Space plays', async () => (await page.locator('#replay-play').getAttribute('aria-pressed')) === 'true');
    await page.keyboard.press(' ');
    await until('Space pauses', async () => (await page.locator('#replay-play').getAttribute('aria-pressed')) === 'false');
    // At 50× the rest of the run takes under a second; then it stops and shows Play.
    await page.locator('#replay-speed').selectOption('50');
    await page.locator('#replay-play').click();
    await until('the end', async () => (await replay_read()).index === n_replay - 1 &&
      (await page.locator('#replay-play').textContent()) === 'Play', 3000);
    expect((await page.locator('#replay-play').getAttribute('aria-pressed')) === 'false', 'still pressed at the end');
    return `${rate.toFixed(0)} samples/s at 10× (expected 100)`;
  });

  await check('Back to live leaves replay mode', async () => {
    await page.locator('#replay-close').click();
    await until('live', async () => (await page.locator('body').getAttribute('data-replay')) === 'off');
    expect(!(await page.locator('#replay-controls').isVisible()), 'replay controls still shown');
    const attrs = await page.evaluate(() => Object.keys(document.getElementById('map').dataset).filter((k) => k.startsWith('replay')));
    expect(attrs.length === 0, 'replay attributes left: ' + attrs.join(', '));
    const x0 = Number(await page.locator('#map').getAttribute('data-boat-x'));
    await until('the live boat drawn again', async () => Number(await page.locator('#map').getAttribute('data-boat-x')) > x0);
    expect((await page.locator('#map').getAttribute('data-wave-dir')) === null, 'the replay\'s waves left in live calm water');
    expect((await page.locator('#runs-table tr[aria-current]').count()) === 0, 'a row still marked replayed');
  });

  await check('zoom keys and follow toggle', async () => {
    await page.locator('#map').focus();
    const s0 = Number(await page.locator('#map').getAttribute('data-scale'));
    await page.keyboard.press('+');
    await until('zoomed in', async () => Number(await page.locator('#map').getAttribute('data-scale')) > s0 * 1.2);
    await page.getByLabel('Follow the boat (F key)').check();
    await sleep(200);
    const px = Number(await page.locator('#map').getAttribute('data-boat-px'));
    const w = await page.evaluate(() => document.getElementById('map').clientWidth);
    expect(Math.abs(px - w / 2) < 3, `followed boat at x ${px} px, centre ${w / 2}`);
    // Fit frames boat and berth: both inside the map.
    await page.keyboard.press('0');
    await sleep(200);
    const inside = await page.evaluate(() => {
      const c = document.getElementById('map');
      return Number(c.dataset.boatPx) > 0 && Number(c.dataset.boatPx) < c.clientWidth &&
        Number(c.dataset.berthPy) > 0 && Number(c.dataset.berthPy) < c.clientHeight &&
        Number(c.dataset.berthPx) > 0 && Number(c.dataset.berthPx) < c.clientWidth;
    });
    expect(inside, 'after fit the boat or the berth is off the map');
    expect(!(await page.getByLabel('Follow the boat (F key)').isChecked()), 'fit left follow on');
  });

  await check('dragging the map pans it and the wheel zooms about the pointer', async () => {
    const map = page.locator('#map');
    const box = await map.boundingBox();
    const read = async () => ({px: Number(await map.getAttribute('data-berth-px')), py: Number(await map.getAttribute('data-berth-py')),
      scale: Number(await map.getAttribute('data-scale'))});
    const a = await read();
    await page.mouse.move(box.x + 300, box.y + 300);
    await page.mouse.down();
    await page.mouse.move(box.x + 360, box.y + 340, {steps: 5});
    await page.mouse.up();
    await sleep(150);
    const b = await read();
    expect(Math.abs(b.px - a.px - 60) < 1 && Math.abs(b.py - a.py - 40) < 1, `berth moved (${a.px}, ${a.py}) → (${b.px}, ${b.py}) for a (60, 40) px drag`);
    // Zooming in about the berth keeps the berth where it is on the screen.
    await page.mouse.move(box.x + b.px, box.y + b.py);
    await page.mouse.wheel(0, -300);
    await until('wheel zoom', async () => (await read()).scale > b.scale * 1.3);
    const c = await read();
    expect(Math.abs(c.px - b.px) < 2 && Math.abs(c.py - b.py) < 2, `berth under the pointer moved (${b.px}, ${b.py}) → (${c.px}, ${c.py})`);
    return `scale ${b.scale} → ${c.scale} px/m`;
  });

  await check('a tap on a touch screen sets a slider', async () => {
    const tablet = await browser.newContext({viewport: {width: 820, height: 1180}, hasTouch: true});
    try {
      const tp = await tablet.newPage();
      tp.on('pageerror', (e) => page_errors.push('tablet: ' + e));
      await tp.goto(base);
      await until('tablet connected', () => tp.locator('#conn').getAttribute('data-state').then((st) => st === 'open'));
      const box = await tp.locator('#rpm').boundingBox();
      await tp.touchscreen.tap(box.x + box.width * 0.75, box.y + box.height / 2);
      const rpm = Number(await tp.locator('#rpm').inputValue());
      expect(rpm > 1300 && rpm < 1700, `rpm ${rpm} after a tap at 75 % of the slider`);
      expect((await tp.locator('#rpm-out').textContent()) === rpm + ' rpm', 'the label does not show the tapped rpm');
      expect(box.height >= 30, `slider only ${box.height} px tall for a finger`);
      return `rpm ${rpm}, slider ${box.height.toFixed(0)} px tall`;
    } finally {
      await tablet.close();
    }
  });

  if (shots) {
    fs.mkdirSync(shots, {recursive: true});
    broadcast({type: 'run', vessel: 'boat1', run_id: 1, condition: 'waves', mode: 'realtime', warp: 1, x0: 10, y0: 0, psi0: 0.35,
      commander: 'dashboard', waves: replay_waves});
    await page.getByRole('button', {name: 'Fit boat and berth (0 key)'}).click();
    await page.evaluate(() => window.scrollTo(0, 0));
    await sleep(200);
    await page.screenshot({path: path.join(shots, 'dashboard-live.png')});
    await page.emulateMedia({colorScheme: 'dark'});
    await sleep(200);
    await page.screenshot({path: path.join(shots, 'dashboard-dark.png')});
    await page.emulateMedia({colorScheme: 'light'});
    await page2.bringToFront();
    await page2.setViewportSize({width: 820, height: 1180});
    await sleep(200);
    await page2.screenshot({path: path.join(shots, 'dashboard-tablet.png'), fullPage: true});
    await page.bringToFront();
    // A replay two thirds through, at 1× (paused for the picture).
    clients[0].send(JSON.stringify(fake_replay('boat1', 1)));
    await until('replay mode', async () => (await page.locator('body').getAttribute('data-replay')) === 'on');
    await page.locator('#replay-speed').selectOption('1');
    await page.locator('#replay-seek').fill(String(Math.round(n_replay * 2 / 3)));
    await page.evaluate(() => window.scrollTo(0, 0));
    await sleep(300);
    await page.screenshot({path: path.join(shots, 'dashboard-replay.png'), fullPage: true});
    await page.locator('#replay-close').click();
    await until('live', async () => (await page.locator('body').getAttribute('data-replay')) === 'off');
  }

  await check('malformed server messages are ignored without a script error', async () => {
    if (feed) { clearInterval(feed); feed = null; }
    await sleep(200);
    const x0 = await page.locator('#map').getAttribute('data-boat-x');
    for (const ws of clients) {
      if (ws.readyState !== 1) continue;
      for (const text of ['not json', '[1,2]', 'null', '{"type":"state","vessel":"boat1","x":null,"y":1,"psi":0}',
        '{"type":"state","vessel":"boat1","x":"1e9","y":1,"psi":0}', '{"type":"hello","vessels":"boat1","ship":7}',
        '{"type":"command","vessel":"boat1","source":"ann","t":"x"}', '{"type":"manual","vessel":"boat1","rudder":"a"}',
        '{"type":"goal","x":1}', '{"type":"unknown"}', '{"type":"error","what":5}']) ws.send(text);
    }
    await sleep(300);
    expect((await page.locator('#map').getAttribute('data-boat-x')) === x0, 'a malformed state moved the boat');
    expect(page_errors.length === 0, 'page errors: ' + page_errors.join('; '));
  });

  await check('malformed run, runs and replay messages are ignored without a script error', async () => {
    const ws = clients[0];
    const rows_before = await page.locator('#runs-table tbody tr').count();
    for (const m of [
      {type: 'run'}, {type: 'run', vessel: 5, waves: {direction_rad: 1}}, {type: 'run', vessel: 'boat1', run_id: 'x', waves: 'high'},
      {type: 'run', vessel: 'boat1', run_id: null, warp: 'fast', waves: {model: 3, direction_rad: '1', amplitude_m: null}},
      {type: 'run', vessel: 'boat1', waves: []},
      {type: 'runs'}, {type: 'runs', runs: 'all'}, {type: 'runs', runs: {vessel: 'boat1'}}, {type: 'runs', runs: null},
      {type: 'replay'}, {type: 'replay', vessel: 'boat1', run_id: 1}, {type: 'replay', vessel: 'boat1', run_id: 1, t: 'x'},
      {type: 'replay', vessel: 'boat1', run_id: 1, t: [0, 0.1], x: [1], y: [1, 2], psi: [0, 0]},
      {type: 'replay', vessel: 'boat1', run_id: 1, t: [0, 0.1], x: [1, 2], y: [1, 2], psi: null},
      {type: 'replay', vessel: 'boat1', run_id: 1, t: [0, 0.1], x: [1, 2], y: [1, 2], psi: [0, 0], rudder: [0]},
      {type: 'replay', vessel: 'boat1', run_id: 1, t: [null, 'a'], x: [1, 2], y: [1, 2], psi: [0, 0]},
      {type: 'replay', vessel: 'boat1', run_id: 1, t: [], x: [], y: [], psi: []},
      {type: 'replay', vessel: null, run_id: 1, t: [0], x: [1], y: [1], psi: [0]},
      {type: 'replay', vessel: 'boat1', run_id: '1', t: [0], x: [1], y: [1], psi: [0]},
    ]) ws.send(JSON.stringify(m));
    await sleep(300);
    expect((await page.locator('body').getAttribute('data-replay')) === 'off', 'a malformed replay was loaded');
    expect((await page.locator('#runs-table tbody tr').count()) === rows_before, 'a malformed runs answer changed the table');
    expect((await page.locator('#map').getAttribute('data-wave-dir')) === null, 'a malformed run drew waves');
    // Bad rows are left out, bad fields shown as –.
    ws.send(JSON.stringify({type: 'runs', log: 'x.db', runs: [null, 1, 'a', [], {vessel: 'boat1'}, {vessel: 'boat1', run_id: '3'},
      {vessel: 'boat3', run_id: 9, condition: 4, outcome: 5, time_s: '1', steps: null, complete: 'yes', x0: 'a'}]}));
    await until('one good row', async () => (await page.locator('#runs-table tbody tr').count()) === 1);
    const cells = await page.locator('#runs-table tr[data-vessel=boat3][data-run="9"] td').allTextContents();
    expect(JSON.stringify(cells) === JSON.stringify(['boat3', '9', '–', '–', '–', '–', '–', '–', 'Replay']), 'row ' + JSON.stringify(cells));
    // A replay with some bad samples: they are dropped (a null x, a string psi, t going back).
    const r = fake_replay('boat1', 1);
    r.x[5] = null; r.psi[6] = 'north'; r.t[10] = 0.2; r.rudder[20] = 'hard'; r.rpm = null; r.goal = {x: 'a'}; r.waves = {model: 'regular'};
    ws.send(JSON.stringify(r));
    await until('replay mode', async () => (await page.locator('body').getAttribute('data-replay')) === 'on');
    expect(Number(await page.locator('#replay-seek').getAttribute('max')) === n_replay - 4, 'bad samples not dropped: max ' +
      (await page.locator('#replay-seek').getAttribute('max')));
    // The status is drawn with the next frame after the replay loaded.
    expect(await until('no distance without a goal', async () => (await page.locator('#st-dist').textContent()) === '–', 1000)
      .catch(() => false), 'a distance without a goal');
    await page.locator('#replay-play').click();
    await sleep(300);
    await page.keyboard.press('Escape');
    await until('live', async () => (await page.locator('body').getAttribute('data-replay')) === 'off');
    expect(page_errors.length === 0, 'page errors: ' + page_errors.join('; '));
  });

  await check('no page errors and no fetches from elsewhere', async () => {
    expect(page_errors.length === 0, 'page errors: ' + page_errors.join('; '));
    expect(foreign.length === 0, 'foreign requests: ' + foreign.join(', '));
  });
}

async function shutdown() {
  if (feed) clearInterval(feed);
  if (browser) await browser.close().catch(() => {});
  for (const ws of clients) ws.terminate();
  await new Promise((r) => server.close(r));
}

// A hung browser must not hang CTest: give up after 120 s, reaping what was started.
const watchdog = setTimeout(async () => {
  console.log('FAIL watchdog: the run took over 120 s');
  failed += 1;
  await shutdown().catch(() => {});
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(1);
}, 120000);

main()
  .catch((e) => { failed += 1; console.log('FAIL setup: ' + (e && e.stack ? e.stack : e)); })
  .finally(async () => {
    clearTimeout(watchdog);
    await shutdown().catch(() => {});
    console.log(`${passed} passed, ${failed} failed`);
    process.exit(failed === 0 ? 0 : 1);
  });
