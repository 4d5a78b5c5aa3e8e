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

const received = []; // every message a page sent: {client, msg, at_ms}
const clients = [];
const server = http.createServer(serve_static);
const wss = new WebSocketServer({noServer: true});
server.on('upgrade', (req, socket, head) => {
  if (new URL(req.url, 'http://127.0.0.1').pathname !== '/ws') { socket.destroy(); return; }
  wss.handleUpgrade(req, socket, head, (ws) => {
    const id = clients.length;
    clients.push(ws);
    ws.on('message', (data) => {
      try { received.push({client: id, msg: JSON.parse(String(data)), at_ms: Date.now()}); } catch (e) {
        received.push({client: id, msg: {type: 'unparsable', text: String(data)}, at_ms: Date.now()});
      }
    });
    ws.send(JSON.stringify({type: 'hello', vessels: ['boat1'],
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

  await check('the command time series fill from command messages', async () => {
    const plot = page.locator('#plot-rudder');
    // A new run starts the plots afresh, its clock from 0: run 0's sample goes.
    broadcast({type: 'command', vessel: 'boat1', run_id: 0, rudder: 0, rpm: 300, source: 'manual', shadow: false, t: 50});
    broadcast({type: 'command', vessel: 'boat1', run_id: 1, rudder: 0, rpm: 300, source: 'ann', shadow: true, t: 0.1});
    await until('run 1 alone in the plots', async () =>
      (await plot.getAttribute('data-samples-ann')) === '1' && (await plot.getAttribute('data-samples-manual')) === '0');
    for (let k = 0; k < 40; k += 1) {
      const t = boat.t + k * 0.1;
      broadcast({type: 'command', vessel: 'boat1', run_id: 1, rudder: 0.2, rpm: 800, source: 'manual', shadow: false, t});
      broadcast({type: 'command', vessel: 'boat1', run_id: 1, rudder: 0.25 * Math.sin(t), rpm: 600, source: 'ann', shadow: true, t});
      broadcast({type: 'command', vessel: 'boat1', run_id: 1, rudder: -0.1, rpm: 500, source: 'pilot', shadow: true, t});
    }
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
    await page.getByRole('button', {name: 'Start a run from this state'}).click();
    const s = await until('start message', () => sent(0, 'start')[0]);
    expect(s.msg.x === 5 && s.msg.y === -3 && Math.abs(s.msg.psi - 30 * deg) < 1e-12 && s.msg.condition === 'waves' &&
      s.msg.vessel === 'boat1', 'start message ' + JSON.stringify(s.msg));
    await page.getByRole('button', {name: 'Stop the run'}).click();
    await until('stop message', () => sent(0, 'stop').find((r) => r.msg.vessel === 'boat1'));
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
    await page.getByRole('button', {name: 'Fit boat and berth (0 key)'}).click();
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
