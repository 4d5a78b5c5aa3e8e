#!/usr/bin/env node
// The dashboard page in a real browser against the real system: `harbour dashboard` (plant, wave
// provider, logger, ANN controller and pilot in shadow, dashboard) on a private DDS domain over
// loopback, driven through Debian's chromium by playwright-core. What the person does goes
// through the page's own controls; what reached the plant is read back from the SQLite log with
// `harbour export`, never from the page.
//
// Usage: node live_test.js --bin DIR --work DIR [--domain N] [--chromium PATH] [--screenshots DIR]
// Prints one line per check and a closing "N passed, N failed"; exits 1 on any failure. Every
// process it starts is stopped and reaped on every path (a watchdog ends a hung run the same way).
'use strict';

const child_process = require('child_process');
const fs = require('fs');
const path = require('path');

function arg(name, fallback) {
  const i = process.argv.indexOf('--' + name);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}
const bin = path.resolve(arg('bin', path.join(__dirname, '../../build/release/bin')));
const work = path.resolve(arg('work', fs.mkdtempSync('/tmp/harbour-live-')));
const domain = arg('domain', '203');
const chromium_path = arg('chromium', '/usr/bin/chromium');
const shots = arg('screenshots', null);
const harbour = path.join(bin, 'harbour');
// A fresh work directory each time: a log left by an earlier run would already hold run 1.
for (const f of ['train.db', 'live.db', 'model.json', 'simulate.csv']) {
  for (const ext of ['', '-wal', '-shm']) fs.rmSync(path.join(work, f + ext), {force: true});
}
fs.mkdirSync(work, {recursive: true});

let playwright;
try {
  playwright = require('playwright-core');
} catch (e) {
  console.error('live_test: node packages missing (run scripts/install-deps.sh): ' + e.message);
  console.log('0 passed, 1 failed');
  process.exit(1);
}

const deg = Math.PI / 180;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const command_rudder_deg = 20; // the bar's command: rudder +20° at 600 rpm for 30 s
const command_rpm = 600;
const hold_s = 30;

let passed = 0, failed = 0;
function check(name, ok, detail) {
  if (ok) { ++passed; console.log('PASS ' + name + (detail ? ': ' + detail : '')); } else {
    ++failed; console.log('FAIL ' + name + (detail ? ': ' + detail : ''));
  }
  return ok;
}

// ---------- processes ----------
let system = null; // the `harbour dashboard` child
let system_err = '';
let browser = null;

function run_tool(args, what) {
  const r = child_process.spawnSync(harbour, args, {cwd: work, encoding: 'utf8', timeout: 120000});
  if (r.status !== 0) throw new Error(what + ' failed (' + (r.status ?? r.signal) + '): ' + (r.stderr || '').slice(-800));
  return r.stdout;
}

function csv_rows(text) {
  const lines = text.trim().split('\n');
  const head = lines[0].split(',');
  return lines.slice(1).map((l) => {
    const cells = l.split(',');
    const row = {};
    head.forEach((h, i) => { row[h] = Number(cells[i]); });
    return row;
  });
}

function start_system(model) {
  return new Promise((resolve, reject) => {
    system = child_process.spawn(harbour, ['dashboard', '--db', path.join(work, 'live.db'),
      '--http', '127.0.0.1:0', '--domain', domain, '--model', model, '--log-level', 'info'],
    {cwd: work, stdio: ['ignore', 'pipe', 'pipe']});
    let out = '';
    const timer = setTimeout(() => reject(new Error('no URL from harbour dashboard within 30 s')), 30000);
    system.stdout.on('data', (d) => {
      out += d;
      const m = /open (http:\/\/127\.0\.0\.1:\d+\/)/.exec(out);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    system.stderr.on('data', (d) => { system_err += d; });
    system.on('exit', (code, sig) => { clearTimeout(timer); reject(new Error('harbour dashboard exited (' + (code ?? sig) + ') before its URL')); });
  });
}

// SIGTERM to the child we started (it stops its own children), then SIGKILL after 10 s.
function stop_system() {
  return new Promise((resolve) => {
    if (!system || system.exitCode !== null || system.signalCode !== null) { resolve(system ? system.exitCode : null); return; }
    const kill = setTimeout(() => { try { system.kill('SIGKILL'); } catch (e) { /* gone */ } }, 10000);
    // 'close' comes after the last of stderr (the summary line is the last thing written);
    // 'exit' can come before it. A grandchild still holding the pipe must not hang the test.
    system.once('close', (code) => { clearTimeout(kill); resolve(code); });
    system.once('exit', (code) => { clearTimeout(kill); setTimeout(() => resolve(code), 3000); });
    system.kill('SIGTERM');
  });
}

async function cleanup() {
  if (browser) { try { await browser.close(); } catch (e) { /* already closed */ } browser = null; }
  await stop_system();
}

const watchdog = setTimeout(async () => {
  console.log('FAIL watchdog: the test did not finish within 240 s');
  ++failed;
  await cleanup();
  console.log(passed + ' passed, ' + failed + ' failed');
  process.exit(1);
}, 240000);

// ---------- page helpers ----------
const dataset = (page, sel) => page.$eval(sel, (e) => Object.assign({}, e.dataset));
const num = (page, sel) => page.$eval(sel, (e) => Number(e.value));
// The sim time of the newest state the page shows (the docking status' elapsed time, s).
const page_t = async (page) => parseFloat(await page.$eval('#st-time', (e) => e.textContent));

async function open_page(context, url, name) {
  const page = await context.newPage();
  page.on('pageerror', (e) => check(name + ' has no script error', false, e.message));
  await page.goto(url);
  await page.waitForSelector('#conn[data-state="open"]', {timeout: 10000});
  return page;
}

// Sets a range slider to `value` the way a person does: a mouse drag to about the right place,
// then the slider's own arrow keys for the last steps.
async function drag_slider(page, sel, value) {
  const box = await (await page.$(sel)).boundingBox();
  const [min, max] = await page.$eval(sel, (e) => [Number(e.min), Number(e.max)]);
  const y = box.y + box.height / 2;
  await page.mouse.move(box.x + box.width / 2, y);
  await page.mouse.down();
  const x = box.x + ((value - min) / (max - min)) * box.width;
  await page.mouse.move(x, y, {steps: 8});
  await page.mouse.up();
  const dragged = await num(page, sel);
  const step = await page.$eval(sel, (e) => Number(e.step));
  await page.focus(sel);
  for (let i = 0; i < 400; ++i) {
    const v = await num(page, sel);
    if (Math.abs(v - value) < step / 2) break;
    await page.keyboard.press(v < value ? 'ArrowRight' : 'ArrowLeft');
  }
  return dragged;
}

async function main() {
  // A network for the controller in shadow: the pilot's 13 calm demonstrations, a short training.
  run_tool(['campaign', '--conditions', 'calm', '--db', path.join(work, 'train.db'), '--domain', domain, '--quiet'], 'harbour campaign');
  run_tool(['train', '--db', path.join(work, 'train.db'), '--condition', 'calm', '--epochs', '400', '--out', path.join(work, 'model.json')], 'harbour train');

  const url = await start_system(path.join(work, 'model.json'));
  check('harbour dashboard prints its URL', /^http:\/\/127\.0\.0\.1:\d+\/$/.test(url), url);
  const port = new URL(url).port;

  browser = await playwright.chromium.launch({executablePath: chromium_path, headless: true, args: ['--no-sandbox']});
  const context = await browser.newContext({viewport: {width: 1280, height: 860}});
  const foreign = [];
  await context.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if ((u.hostname === '127.0.0.1' && u.port === port) || u.protocol === 'data:') return route.continue();
    foreign.push(u.href);
    return route.abort();
  });

  // ---- page A: a person starts a run and takes the helm ----
  const a = await open_page(context, url, 'page A');
  const rudder_max = await a.$eval('#rudder', (e) => Number(e.max));
  check('the sliders take the ship file\'s limits', rudder_max === 35 && (await a.$eval('#rpm', (e) => Number(e.max))) === 1200,
    'rudder ±' + rudder_max + '°, rpm max ' + (await a.$eval('#rpm', (e) => e.max)));
  await a.fill('#start-x', '0'); await a.fill('#start-y', '0'); await a.fill('#start-psi', '0');
  await a.selectOption('#start-condition', 'calm');
  await a.click('#start');
  await a.waitForFunction(() => document.getElementById('map').dataset.boatX !== undefined, null, {timeout: 10000});
  const first = await dataset(a, '#map');
  check('the live boat appears on the map after Start', Number.isFinite(Number(first.boatX)) && Number.isFinite(Number(first.boatPx)),
    'at x ' + first.boatX + ' m, drawn at ' + first.boatPx + ' px');

  await a.check('input[name="mode"][value="manual"]');
  const dragged = await drag_slider(a, '#rudder', command_rudder_deg);
  check('dragging the rudder slider moves it', Math.abs(dragged) > 5, 'mouse drag to ' + dragged + '°, then arrow keys');
  await drag_slider(a, '#rpm', command_rpm);
  const held_from_ms = Date.now();
  check('the sliders hold the command', (await num(a, '#rudder')) === command_rudder_deg && (await num(a, '#rpm')) === command_rpm,
    (await a.$eval('#rudder-out', (e) => e.textContent)) + ', ' + (await a.$eval('#rpm-out', (e) => e.textContent)));

  // ---- page B: a second person opens the page and sees the same command ----
  const b = await open_page(context, url, 'page B');
  await b.waitForFunction(([r, n]) => Number(document.getElementById('rudder').value) === r
    && Number(document.getElementById('rpm').value) === n, [command_rudder_deg, command_rpm], {timeout: 5000}).catch(() => {});
  check('a second page shows the same command', (await num(b, '#rudder')) === command_rudder_deg && (await num(b, '#rpm')) === command_rpm
    && (await b.$eval('input[name="mode"][value="manual"]', (e) => e.checked)),
  'rudder ' + (await num(b, '#rudder')) + '°, rpm ' + (await num(b, '#rpm')));

  const p0 = await dataset(a, '#map');
  await sleep(8000);
  const p1 = await dataset(a, '#map');
  const moved = Math.hypot(Number(p1.boatX) - Number(p0.boatX), Number(p1.boatY) - Number(p0.boatY));
  check('the page shows the live boat moving', moved > 0.5 && p1.boatPx !== p0.boatPx,
    moved.toFixed(2) + ' m in 8 s, heading ' + (Number(p1.boatPsi) / deg).toFixed(1) + '°');
  for (const [name, page] of [['A', a], ['B', b]]) {
    const d = await dataset(page, '#plot-rpm');
    check('page ' + name + ': the prediction series fill (ANN and pilot in shadow beside manual)',
      Number(d.samplesAnn) > 20 && Number(d.samplesPilot) > 20 && Number(d.samplesManual) > 20,
      'manual ' + d.samplesManual + ', ANN ' + d.samplesAnn + ', pilot ' + d.samplesPilot + ' samples');
  }
  if (shots) {
    fs.mkdirSync(shots, {recursive: true});
    await a.screenshot({path: path.join(shots, 'live-steering.png')});
  }
  // The person keeps the sliders where they are for the rest of the 30 s (and a little more, so
  // that the run's log has the whole hold whatever step the command reached the plant at).
  const rest = held_from_ms + (hold_s + 3) * 1000 - Date.now();
  if (rest > 0) await sleep(rest);

  // ---- the dead-man: the steering page goes away ----
  const t_close = await page_t(b);
  const t_close_text = await b.$eval('#st-time', (e) => e.textContent);
  await a.close();
  await sleep(3500);

  // ---- bad commands from a page: each refused with an error and counted, the server stays up ----
  const bad = await b.evaluate(async () => {
    const ws = new WebSocket('ws://' + location.host + '/ws');
    const answers = [];
    ws.onmessage = (e) => { try { const m = JSON.parse(e.data); if (m.type === 'error') answers.push(m); } catch (x) { /* ignore */ } };
    await new Promise((r) => { ws.onopen = r; });
    const frames = [
      '{"type":"manual","vessel":"boat1","rudder":NaN,"rpm":0}',
      '{"type":"manual","vessel":"boat1","rudder":2.0,"rpm":0}',
      '{"type":"manual","vessel":"boat1","rudder":0,"rpm":99999}',
      '{"type":"manual","vessel":"boat1","rudder":"left","rpm":0}',
      '{"type":',
      '{"type":"manual","vessel":"boat1","pad":"' + 'x'.repeat(8192) + '"}',
    ];
    for (const f of frames) { ws.send(f); await new Promise((r) => setTimeout(r, 150)); }
    await new Promise((r) => setTimeout(r, 500));
    const open = ws.readyState === WebSocket.OPEN;
    ws.close();
    return {answers, open, sent: frames.length};
  });
  const counts = bad.answers.map((m) => m.refused);
  check('bad commands (NaN, out of range, a string, malformed JSON, an 8 KiB frame) are each refused and counted',
    bad.answers.length === bad.sent && counts.every((c, i) => i === 0 || c === counts[i - 1] + 1),
    bad.answers.map((m) => m.what.slice(0, 40)).join(' | ') + ' → refused ' + counts.join(','));
  check('the socket stays open after the bad commands', bad.open);
  const c = await open_page(context, url, 'page C');
  const tc0 = await page_t(b);
  await sleep(1000);
  const tc1 = await page_t(b);
  check('the server keeps serving: a new page connects and states still flow', tc1 > tc0, 'boat t ' + tc0 + ' → ' + tc1 + ' s');
  await c.close();

  // ---- stop, and wait for the logger's verdict ----
  await b.click('#stop');
  await b.waitForFunction(() => document.querySelectorAll('#runs-table tbody tr[data-run]').length > 0, null, {timeout: 15000}).catch(() => {});
  const run_rows = await b.$$eval('#runs-table tbody tr[data-run]', (rows) => rows.map((r) => ({vessel: r.dataset.vessel, run: r.dataset.run, text: r.textContent})));
  check('the runs table lists the run after it is logged', run_rows.length >= 1 && run_rows.some((r) => r.run === '1'),
    run_rows.map((r) => r.vessel + '/' + r.run + ' ' + r.text.replace(/\s+/g, ' ').trim()).join('; '));

  // ---- what the plant did, from the log ----
  const log = csv_rows(run_tool(['export', '--db', path.join(work, 'live.db'), '--run', '1', '--csv', '-'], 'harbour export'));
  const held = log.findIndex((r) => Math.abs(r.rudder_deg - command_rudder_deg) < 1e-6 && Math.abs(r.rpm - command_rpm) < 1e-6);
  let bar_ok = false, bar_detail = 'the command never reached the plant';
  if (held >= 0) {
    const start = log[held];
    const end_i = log.findIndex((r, i) => i > held && r.t >= start.t + hold_s - 1e-6);
    const kept = end_i > 0 && log.slice(held, end_i + 1).every((r) => Math.abs(r.rudder_deg - command_rudder_deg) < 1e-6 && Math.abs(r.rpm - command_rpm) < 1e-6);
    if (end_i > 0) {
      const end = log[end_i];
      // The model alone, from the logged state at which the plant first had the command.
      run_tool(['simulate', '--initial', [start.x, start.y, start.psi_deg, start.u, start.v, start.r_deg_s].join(','),
        '--rudder-deg', String(command_rudder_deg), '--rpm', String(command_rpm),
        '--duration', (Math.round((end.t - start.t) * 10) / 10).toFixed(1), '--out', path.join(work, 'simulate.csv')], 'harbour simulate');
      const sim = csv_rows(fs.readFileSync(path.join(work, 'simulate.csv'), 'utf8'));
      const r_sim = sim[sim.length - 1].r_deg_s;
      const err = Math.abs(end.r_deg_s - r_sim) / Math.abs(r_sim);
      bar_ok = kept && err <= 0.02 && Math.abs(r_sim) > 0.5;
      bar_detail = 'logged yaw rate after ' + (end.t - start.t).toFixed(1) + ' s at ' + command_rudder_deg + '°/' + command_rpm + ' rpm: '
        + end.r_deg_s.toFixed(4) + ' °/s, harbour simulate ' + r_sim.toFixed(4) + ' °/s, ' + (100 * err).toFixed(2) + ' % (bar 2 %)'
        + (kept ? '' : '; the command did not hold');
    }
  }
  check('a person\'s slider movement reaches the plant (logged yaw rate within 2 % of harbour simulate)', bar_ok, bar_detail);
  const turned = log.length > 0 ? log[log.length - 1].psi_deg - log[0].psi_deg : 0;
  check('dragging the rudder slider makes the plant turn to port (logged heading)', turned < -30, 'heading changed by ' + turned.toFixed(1) + '° (positive rudder turns the bow to port)');

  // The dead-man: after the steering page closed, rpm 0 within 1 s (plus a step), the rudder held.
  let dm_ok = false, dm_detail = 'no time read from the page at the close';
  if (Number.isFinite(t_close)) {
    const first_zero = log.findIndex((r) => r.t > t_close - 0.2 && r.rpm === 0);
    if (first_zero >= 0) {
      const z = log[first_zero];
      const after = log.slice(first_zero);
      const slowed = after[after.length - 1].u < z.u - 0.05;
      dm_ok = z.t - t_close <= 1.5 && after.every((r) => r.rpm === 0 && Math.abs(r.rudder_deg - command_rudder_deg) < 1e-6) && slowed;
      dm_detail = 'page closed at t ' + t_close.toFixed(1) + ' s (page showed ' + t_close_text + '), rpm 0 from t ' + z.t.toFixed(1)
        + ' s, rudder held at ' + z.rudder_deg.toFixed(1) + '°, surge ' + z.u.toFixed(3) + ' → ' + after[after.length - 1].u.toFixed(3) + ' m/s';
    } else dm_detail = 'rpm never went to 0 after t ' + t_close;
  }
  check('the dead-man stops the boat (logged commands and surge)', dm_ok, dm_detail);

  // ---- replay of the logged run on page B ----
  const btn = await b.$('#runs-table tbody tr[data-run="1"] .replay-btn');
  if (check('the run has a Replay button', btn !== null)) {
    await btn.click();
    await b.waitForFunction(() => document.body.dataset.replay === 'on', null, {timeout: 10000}).catch(() => {});
    check('replay mode is entered', await b.evaluate(() => document.body.dataset.replay === 'on'));
    const last = await b.$eval('#replay-seek', (e) => Number(e.max));
    await b.$eval('#replay-seek', (e) => { e.value = e.max; e.dispatchEvent(new Event('input', {bubbles: true})); });
    await sleep(300);
    const d = await dataset(b, '#map');
    const end = log[log.length - 1];
    const off = Math.hypot(Number(d.replayX) - end.x, Number(d.replayY) - end.y);
    check('replay draws the logged run: the last sample sits where the log ends', last >= log.length - 1 && off < 0.01,
      'replay index ' + d.replayIndex + ' of ' + last + ' at (' + d.replayX + ', ' + d.replayY + ') m, log ends at (' + end.x.toFixed(3) + ', ' + end.y.toFixed(3) + ') m');
    await b.$eval('#replay-seek', (e) => { e.value = 0; e.dispatchEvent(new Event('input', {bubbles: true})); });
    await b.selectOption('#replay-speed', '10');
    await b.click('#replay-play');
    await sleep(1500);
    const i1 = Number((await dataset(b, '#map')).replayIndex);
    check('replay plays at the chosen speed', i1 > 50 && i1 < 300, 'index 0 → ' + i1 + ' in 1.5 s at 10× (10 samples per sim second: ~150)');
    if (shots) await b.screenshot({path: path.join(shots, 'live-replay.png')});
    await b.click('#replay-close');
    check('back to live leaves replay', await b.evaluate(() => document.body.dataset.replay !== 'on'));
  }
  check('no request left loopback', foreign.length === 0, foreign.join(', '));

  await browser.close();
  browser = null;
  const code = await stop_system();
  const summary = /dashboard summary: .*/.exec(system_err);
  const refused = summary ? Number(/refused (\d+)/.exec(summary[0])[1]) : -1;
  check('harbour dashboard stops cleanly on SIGTERM and counted the refusals', code === 0 && refused >= bad.sent,
    'exit ' + code + '; ' + (summary ? summary[0] : 'no summary line'));
}

main().catch((e) => { check('the test ran to its end', false, e.stack || String(e)); })
  .finally(async () => {
    await cleanup();
    clearTimeout(watchdog);
    if (failed > 0) {
      fs.writeFileSync(path.join(work, 'harbour-dashboard.stderr'), system_err);
      console.log('the system\'s output: ' + path.join(work, 'harbour-dashboard.stderr'));
    }
    console.log(passed + ' passed, ' + failed + ' failed');
    process.exit(failed > 0 ? 1 : 0);
  });
