// harbour dashboard page. Plain JS and Canvas, no build step, nothing fetched from elsewhere.
// Frames: harbour x north (up on the map), y east (right), metres; psi in rad from north towards
// east; rudder in rad on the wire, degrees on the sliders; rpm in rev/min.
'use strict';

const deg = Math.PI / 180;
const stale_after_s = 1.0; // data older than this (server age + time since it arrived) is stale
const series_window_s = 60.0; // width of the command plots, in the commands' own time t (s)
const manual_period_ms = 100; // manual commands at 10 Hz; the server's dead-man allows 1 s
const trail_max = 3000; // points kept per vessel (a 20 Hz feed: 150 s)
const replay_speeds = [0.5, 1, 2, 5, 10, 50]; // logged sim seconds per wall second
const replay_frame_max_s = 0.25; // a replay advances at most this much wall time per frame (s)
const track_points_max = 4000; // a replayed track is drawn through at most this many points
const end_kinds = ['DOCKED', 'TIMEOUT', 'ABORTED', 'FAULT', 'STOPPED']; // events that end a run
const no_log_text = 'no log (start the dashboard with --db FILE)';
const runs_after_logged_ms = 1000; // LOGGED events ask for the runs table at most once a second

const ui = {
  conn: document.getElementById('conn'),
  vessel: document.getElementById('vessel'),
  map: document.getElementById('map'),
  follow: document.getElementById('follow'),
  vessels: document.getElementById('vessels'),
  rudder: document.getElementById('rudder'),
  rudder_out: document.getElementById('rudder-out'),
  rpm: document.getElementById('rpm'),
  rpm_out: document.getElementById('rpm-out'),
  manual_state: document.getElementById('manual-state'),
  plot_rudder: document.getElementById('plot-rudder'),
  plot_rpm: document.getElementById('plot-rpm'),
  error: document.getElementById('error'),
  warp: document.getElementById('start-warp'),
  run_info: document.getElementById('run-info'),
  h_pred: document.getElementById('h-pred'),
  runs_refresh: document.getElementById('runs-refresh'),
  runs_status: document.getElementById('runs-status'),
  runs_body: document.querySelector('#runs-table tbody'),
  replay_controls: document.getElementById('replay-controls'),
  replay_title: document.getElementById('replay-title'),
  replay_play: document.getElementById('replay-play'),
  replay_seek: document.getElementById('replay-seek'),
  replay_speed: document.getElementById('replay-speed'),
  replay_time: document.getElementById('replay-time'),
  replay_close: document.getElementById('replay-close'),
};

const model = {
  ship: {length_m: 9.45, beam_m: 2.5},
  vessels: new Map(), // name → {state, received_ms, trail: [[x, y]], run_id}
  // Berth (x north m, y east m, psi rad) and the tolerance as a fraction of each component.
  goal: {x: 75, y: 35, psi: 15 * deg, tolerance: 0.05},
  selected: null,
  outcome: new Map(), // vessel → event
  series: {manual: [], ann: [], pilot: []}, // {t s, rudder rad, rpm}
  series_run: null, // run_id the series belong to
  mode: 'ann',
  manual_active: false,
  // This page steers only after its own person took over or moved a slider in manual; a page that
  // merely sees manual control active (another page steering) shows it without echoing commands.
  steering: false,
  last_user_input_ms: -Infinity, // performance.now() of the last slider move (ms)
  log: null, // the server's run log (hello.log): a path, or null without one
  hello_seen: false,
  run_info: new Map(), // vessel → its newest `run` message, checked (waves parsed)
  runs: [], // the logged runs from the last `runs` answer, oldest first
  replay: null, // the loaded replay (see accept_replay), or null while live
  pending_replay: null, // {vessel, run_id} asked for and not yet answered
};

// View: the harbour point at the canvas centre (m) and the scale in pixels per metre; the scale is
// chosen at the first frame so that about 100 m of harbour, start to berth, fits the map.
const view = {cx: 40, cy: 20, scale: 0};
let live_view = null; // the live view, kept while a replay is shown

let socket = null;
function send(msg) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(msg));
}

function connect() {
  socket = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');
  socket.onopen = () => { ui.conn.textContent = 'connected'; ui.conn.dataset.state = 'open'; };
  socket.onclose = () => {
    ui.conn.textContent = 'disconnected, retrying'; ui.conn.dataset.state = 'closed';
    setTimeout(connect, 1000);
  };
  socket.onmessage = (ev) => {
    let msg;
    try { msg = JSON.parse(ev.data); } catch (e) { return; }
    if (msg && typeof msg === 'object') handle(msg);
  };
}

const finite = (v) => typeof v === 'number' && Number.isFinite(v);

function vessel_entry(name) {
  let v = model.vessels.get(name);
  if (!v) {
    v = {state: null, received_ms: 0, trail: [], run_id: null};
    model.vessels.set(name, v);
    const opt = document.createElement('option');
    opt.value = name; opt.textContent = name;
    ui.vessel.appendChild(opt);
    if (model.selected === null) { model.selected = name; ui.vessel.value = name; }
  }
  return v;
}

function handle(msg) {
  // One frame of the server's push tick: the messages in order (a batch holds no batch).
  if (msg.type === 'batch') {
    if (Array.isArray(msg.messages)) {
      for (const m of msg.messages) if (m && typeof m === 'object' && !Array.isArray(m) && m.type !== 'batch') handle(m);
    }
    return;
  }
  // The stream (states, commands) is drawn at its own pace; anything else — an event, a goal, the
  // answer to a person's request — at once.
  if (msg.type === 'state' || msg.type === 'command') data_arrived(); else schedule();
  switch (msg.type) {
  case 'hello':
    if (msg.ship && finite(msg.ship.length_m) && finite(msg.ship.beam_m)) {
      model.ship = {length_m: msg.ship.length_m, beam_m: msg.ship.beam_m};
    }
    if (msg.ship) set_limits(msg.ship);
    if (Array.isArray(msg.vessels)) msg.vessels.forEach((n) => { if (typeof n === 'string') vessel_entry(n); });
    // Without a log (or from a server that does not say) there is nothing to list or replay.
    model.log = typeof msg.log === 'string' ? msg.log : null;
    model.hello_seen = true;
    if (model.log === null) { model.runs = []; ui.runs_status.textContent = no_log_text; } else {
      ui.runs_status.textContent = 'log ' + model.log + ': asking for the runs…';
      request_runs();
    }
    render_runs();
    break;
  case 'run': accept_run(msg); break;
  case 'runs': accept_runs(msg); break;
  case 'replay': accept_replay(msg); break;
  case 'state': {
    if (typeof msg.vessel !== 'string' || !finite(msg.x) || !finite(msg.y) || !finite(msg.psi)) return;
    const v = vessel_entry(msg.vessel);
    if (v.run_id !== msg.run_id) { v.trail = []; v.run_id = msg.run_id; model.outcome.delete(msg.vessel); }
    v.state = msg; v.received_ms = performance.now();
    v.trail.push([msg.x, msg.y]);
    if (v.trail.length > trail_max) v.trail.splice(0, v.trail.length - trail_max);
    break;
  }
  case 'command': {
    if (msg.vessel !== model.selected || !finite(msg.t)) return;
    const s = model.series[msg.source];
    if (!s) return;
    // A new run restarts the clock: its plots start empty.
    if (msg.run_id !== model.series_run) {
      for (const a of Object.values(model.series)) a.length = 0;
      model.series_run = msg.run_id;
    }
    s.push({t: msg.t, rudder: finite(msg.rudder) ? msg.rudder : NaN, rpm: finite(msg.rpm) ? msg.rpm : NaN});
    const newest = Math.max(...Object.values(model.series).map((a) => a.length ? a[a.length - 1].t : -Infinity));
    for (const a of Object.values(model.series)) {
      while (a.length && (a[0].t < newest - series_window_s || a[0].t > newest)) a.shift();
    }
    break;
  }
  case 'event':
    // STARTED opens a run (no outcome yet); the others end it.
    if (typeof msg.vessel !== 'string') return;
    if (msg.kind === 'STARTED') model.outcome.delete(msg.vessel);
    else if (end_kinds.includes(msg.kind)) model.outcome.set(msg.vessel, msg);
    // The logger has the whole run: the table can show it.
    if (msg.kind === 'LOGGED' && model.log !== null) request_runs_soon();
    break;
  case 'goal':
    if (finite(msg.x) && finite(msg.y) && finite(msg.psi)) {
      model.goal = {x: msg.x, y: msg.y, psi: msg.psi, tolerance: finite(msg.tolerance) ? msg.tolerance : model.goal.tolerance};
    }
    break;
  case 'manual':
    if (msg.vessel !== model.selected) return;
    model.manual_active = !!msg.active;
    // Follow the server's command (another page steering) unless this person is moving a slider.
    if (performance.now() - model.last_user_input_ms > 500) {
      if (finite(msg.rudder)) ui.rudder.value = String(msg.rudder / deg);
      if (finite(msg.rpm)) ui.rpm.value = String(msg.rpm);
      show_slider_values();
    }
    // The server's mode says who commands; without it, active manual control implies manual.
    {
      const mode = ['manual', 'ann', 'pilot'].includes(msg.mode) ? msg.mode : model.manual_active ? 'manual' : null;
      // Someone handed the boat back: stop streaming, or the next slider command would retake it.
      if (mode && mode !== 'manual') model.steering = false;
      if (mode && mode !== model.mode) set_mode(mode, false);
    }
    ui.manual_state.textContent = msg.active ? 'Manual control active' : 'Manual control inactive';
    break;
  case 'error':
    ui.error.textContent = typeof msg.what === 'string' ? 'Server: ' + msg.what : 'Server error';
    // A replay asked for and refused: say so where it was asked.
    if (model.pending_replay) {
      ui.runs_status.textContent = 'replay of ' + model.pending_replay.vessel + ' run ' + model.pending_replay.run_id +
        ' refused' + (typeof msg.what === 'string' ? ': ' + msg.what : '');
      model.pending_replay = null;
    }
    break;
  default:
    break;
  }
}

// ---------- runs, the runs table and replays ----------
const text_or = (v, none) => typeof v === 'string' && v !== '' ? v : none;
const is_object = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

// A `waves` object of run/replay: direction_rad (towards, from north towards east) is needed to
// draw it; anything else missing is left out of the label. Malformed: treated as none.
function parse_waves(w) {
  if (!is_object(w) || !finite(w.direction_rad)) return null;
  return {
    model: text_or(w.model, ''), direction_rad: w.direction_rad,
    amplitude_m: finite(w.amplitude_m) ? w.amplitude_m : null, hs_m: finite(w.hs_m) ? w.hs_m : null,
  };
}

// A heading or direction in rad → degrees in [0, 360), rounded to `digits` decimals.
function compass_deg(rad, digits) {
  const d = ((rad / deg) % 360 + 360) % 360;
  const s = d.toFixed(digits);
  return Number(s) >= 360 ? (0).toFixed(digits) : s;
}

function waves_label(w) {
  let s = 'waves towards ' + compass_deg(w.direction_rad, 0) + '°';
  if (w.model === 'irregular') { if (w.hs_m !== null) s += ', Hs ' + w.hs_m.toFixed(2) + ' m'; } else if (w.amplitude_m !== null) {
    s += ', a ' + w.amplitude_m.toFixed(2) + ' m';
  } else if (w.hs_m !== null) s += ', Hs ' + w.hs_m.toFixed(2) + ' m';
  return s;
}

// The newest `run` (RunControl START) per vessel: the one received last.
function accept_run(msg) {
  if (typeof msg.vessel !== 'string' || msg.vessel === '') return;
  model.run_info.set(msg.vessel, {
    vessel: msg.vessel, run_id: finite(msg.run_id) ? msg.run_id : null,
    condition: text_or(msg.condition, ''), mode: text_or(msg.mode, ''), warp: finite(msg.warp) ? msg.warp : null,
    commander: text_or(msg.commander, ''), waves: parse_waves(msg.waves),
  });
}

let runs_asked_ms = -Infinity, runs_timer = null;
function request_runs() { runs_asked_ms = performance.now(); send({type: 'runs'}); }
// After a LOGGED event: at once, or (a campaign logging runs quickly) one request at the end of
// the second since the last, so that every LOGGED is followed by a request.
function request_runs_soon() {
  const wait_ms = runs_asked_ms + runs_after_logged_ms - performance.now();
  if (wait_ms <= 0) { request_runs(); return; }
  if (runs_timer === null) {
    runs_timer = setTimeout(() => { runs_timer = null; if (model.log !== null) request_runs(); }, wait_ms);
  }
}

// The runs table: rows without a vessel or a numeric run id are left out; other fields may be
// null (a run not ended, or not logged whole) and show as –.
function accept_runs(msg) {
  if (!Array.isArray(msg.runs)) return;
  const rows = [];
  for (const e of msg.runs) {
    if (!is_object(e) || typeof e.vessel !== 'string' || e.vessel === '' || !finite(e.run_id)) continue;
    rows.push({
      vessel: e.vessel, run_id: e.run_id, condition: text_or(e.condition, null), mode: text_or(e.mode, null),
      outcome: text_or(e.outcome, null), time_s: finite(e.time_s) ? e.time_s : null,
      steps: finite(e.steps) ? e.steps : null, complete: typeof e.complete === 'boolean' ? e.complete : null,
      commander: text_or(e.commander, null), x0: finite(e.x0) ? e.x0 : null, y0: finite(e.y0) ? e.y0 : null,
      psi0: finite(e.psi0) ? e.psi0 : null,
    });
  }
  model.runs = rows;
  const log = typeof msg.log === 'string' ? msg.log : model.log;
  ui.runs_status.textContent = rows.length + (rows.length === 1 ? ' run' : ' runs') + (log ? ' in ' + log : '');
  render_runs();
}

function render_runs() {
  const no_log = model.log === null;
  ui.runs_refresh.disabled = no_log;
  const body = ui.runs_body;
  while (body.firstChild) body.firstChild.remove();
  // Newest first: the server sends the newest last.
  for (let i = model.runs.length - 1; i >= 0; i -= 1) {
    const r = model.runs[i];
    const tr = document.createElement('tr');
    tr.dataset.vessel = r.vessel; tr.dataset.run = String(r.run_id);
    const cell = (text, cls) => {
      const td = document.createElement('td');
      td.textContent = text;
      if (cls) td.className = cls;
      tr.appendChild(td);
      return td;
    };
    cell(r.vessel);
    cell(String(r.run_id), 'num');
    cell(r.condition || '–');
    cell(r.mode || '–');
    cell(r.outcome || '–', r.outcome ? 'outcome-' + r.outcome.replace(/[^A-Za-z]/g, '') : '');
    cell(r.time_s !== null ? r.time_s.toFixed(1) : '–', 'num');
    cell(r.steps !== null ? String(Math.round(r.steps)) : '–', 'num');
    const c = cell(r.complete === true ? '✓' : r.complete === false ? '✗' : '–');
    c.title = r.complete === true ? 'logged whole' : r.complete === false ? 'steps missing from the log' : 'not known';
    const start = [r.x0, r.y0].every((v) => v !== null) ?
      'from (' + r.x0.toFixed(1) + ', ' + r.y0.toFixed(1) + ') m' + (r.psi0 !== null ? ', ψ ' + (r.psi0 / deg).toFixed(1) + '°' : '') : '';
    tr.title = [start, r.commander ? 'commander ' + r.commander : ''].filter((s) => s).join(', ');
    const td = document.createElement('td');
    const b = document.createElement('button');
    b.type = 'button'; b.className = 'replay-btn'; b.textContent = 'Replay'; b.disabled = no_log;
    b.setAttribute('aria-label', 'Replay ' + r.vessel + ' run ' + r.run_id);
    b.addEventListener('click', () => request_replay(r.vessel, r.run_id));
    td.appendChild(b); tr.appendChild(td);
    body.appendChild(tr);
  }
  mark_replayed_row();
}

function mark_replayed_row() {
  const r = model.replay;
  for (const tr of ui.runs_body.children) {
    if (r && tr.dataset.vessel === r.vessel && tr.dataset.run === String(r.run_id)) tr.setAttribute('aria-current', 'true');
    else tr.removeAttribute('aria-current');
  }
}

function request_replay(vessel, run_id) {
  if (model.log === null) return;
  model.pending_replay = {vessel, run_id};
  ui.runs_status.textContent = 'loading ' + vessel + ' run ' + run_id + '…';
  send({type: 'replay', vessel, run_id});
}

// A replay answer. t, x, y, psi must be arrays of one length n ≥ 1 (the other arrays, when
// arrays, of that length too): else the whole message is ignored. A sample whose t, x, y or psi is
// not a number, or whose t goes back, is dropped; a rudder or rpm that is not a number is no
// command at that sample.
function accept_replay(msg) {
  const who = (typeof msg.vessel === 'string' ? msg.vessel : '?') + ' run ' + (finite(msg.run_id) ? msg.run_id : '?');
  const bad = (why) => { ui.runs_status.textContent = 'replay of ' + who + ' ignored: ' + why; model.pending_replay = null; };
  if (typeof msg.vessel !== 'string' || msg.vessel === '' || !finite(msg.run_id)) return bad('no vessel or run id');
  const n = Array.isArray(msg.t) ? msg.t.length : 0;
  if (n === 0) return bad('no samples');
  for (const k of ['x', 'y', 'psi']) if (!Array.isArray(msg[k]) || msg[k].length !== n) return bad(k + ' is not ' + n + ' samples');
  for (const k of ['u', 'v', 'r', 'rudder', 'rpm']) {
    if (Array.isArray(msg[k]) && msg[k].length !== n) return bad(k + ' is not ' + n + ' samples');
  }
  const r = {vessel: msg.vessel, run_id: msg.run_id, condition: text_or(msg.condition, ''), outcome: text_or(msg.outcome, null),
    decimated: finite(msg.decimated) && msg.decimated >= 1 ? msg.decimated : 1, waves: parse_waves(msg.waves), goal: null,
    t: [], x: [], y: [], psi: [], rudder: [], rpm: [], index: 0, t_now: 0, playing: false, last_ms: 0};
  const g = msg.goal;
  if (is_object(g) && finite(g.x) && finite(g.y) && finite(g.psi)) {
    r.goal = {x: g.x, y: g.y, psi: g.psi, tolerance: finite(g.tolerance) && g.tolerance >= 0 ? g.tolerance : 0.05};
  }
  const rudder = Array.isArray(msg.rudder) ? msg.rudder : null, rpm = Array.isArray(msg.rpm) ? msg.rpm : null;
  for (let i = 0; i < n; i += 1) {
    const t = msg.t[i], x = msg.x[i], y = msg.y[i], psi = msg.psi[i];
    if (!finite(t) || !finite(x) || !finite(y) || !finite(psi)) continue;
    if (r.t.length && t < r.t[r.t.length - 1]) continue;
    r.t.push(t); r.x.push(x); r.y.push(y); r.psi.push(psi);
    r.rudder.push(rudder && finite(rudder[i]) ? rudder[i] : NaN);
    r.rpm.push(rpm && finite(rpm[i]) ? rpm[i] : NaN);
  }
  if (r.t.length === 0) return bad('no usable sample');
  model.pending_replay = null;
  const dropped = n - r.t.length;
  ui.runs_status.textContent = 'replaying ' + who + ': ' + r.t.length + ' samples' +
    (r.decimated > 1 ? ' (every ' + r.decimated + ' steps)' : '') + (dropped ? ', ' + dropped + ' malformed dropped' : '');
  enter_replay(r);
}

function enter_replay(r) {
  const was_live = model.replay === null;
  if (was_live) live_view = {cx: view.cx, cy: view.cy, scale: view.scale};
  model.replay = r;
  document.body.dataset.replay = 'on';
  ui.replay_controls.hidden = false;
  ui.replay_title.textContent = r.vessel + ' run ' + r.run_id + ' (replay)';
  ui.replay_seek.max = String(r.t.length - 1);
  set_replay_playing(false);
  set_replay_index(0);
  ui.h_pred.textContent = 'Logged commands, 60 s up to the replayed sample';
  mark_replayed_row();
  if (view.scale > 0) fit();
  ui.replay_play.focus();
}

function leave_replay() {
  if (model.replay === null) return;
  const had_focus = ui.replay_controls.contains(document.activeElement);
  model.replay = null;
  document.body.dataset.replay = 'off';
  ui.replay_controls.hidden = true;
  const d = ui.map.dataset;
  for (const k of ['replayIndex', 'replayX', 'replayY', 'replayPsi', 'replayPx', 'replayPy']) delete d[k];
  if (live_view) { Object.assign(view, live_view); live_view = null; }
  ui.h_pred.textContent = 'Commands, last 60 s';
  mark_replayed_row();
  // The bar that had the focus is gone: give it to the map.
  if (had_focus) ui.map.focus({preventScroll: true});
}

function set_replay_index(i) {
  const r = model.replay;
  if (!r) return;
  i = Math.max(0, Math.min(r.t.length - 1, Math.round(i)));
  r.index = i; r.t_now = r.t[i];
  show_replay_position();
}

function show_replay_position() {
  const r = model.replay;
  if (String(r.index) !== ui.replay_seek.value) ui.replay_seek.value = String(r.index);
  const text = 't = ' + r.t_now.toFixed(1) + ' s / ' + r.t[r.t.length - 1].toFixed(1) + ' s';
  if (ui.replay_time.textContent !== text) ui.replay_time.textContent = text;
  ui.replay_seek.setAttribute('aria-valuetext', 'sample ' + r.index + ' of ' + (r.t.length - 1) + ', ' + text);
}

function set_replay_playing(on) {
  const r = model.replay;
  if (r) {
    // Play at the end starts again from the beginning.
    if (on && r.index >= r.t.length - 1) set_replay_index(0);
    r.playing = on; r.last_ms = performance.now();
  }
  ui.replay_play.textContent = on ? 'Pause' : 'Play';
  ui.replay_play.setAttribute('aria-pressed', String(on));
  ui.replay_play.setAttribute('aria-label', on ? 'Pause the replay' : 'Play the replay');
}

function replay_speed() {
  const s = Number(ui.replay_speed.value);
  return replay_speeds.includes(s) ? s : 1;
}

// Index of the last sample at or before t (the samples' t never go back).
function sample_at(t_arr, t) {
  let lo = 0, hi = t_arr.length - 1;
  if (t <= t_arr[0]) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (t_arr[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

// Playback: the logged time advances by speed × the wall time since the last frame.
function tick_replay(now) {
  const r = model.replay;
  if (!r || !r.playing) return;
  const dt = Math.min(replay_frame_max_s, Math.max(0, (now - r.last_ms) / 1000));
  r.last_ms = now;
  r.t_now += dt * replay_speed();
  const t_end = r.t[r.t.length - 1];
  if (r.t_now >= t_end) {
    r.t_now = t_end; r.index = r.t.length - 1;
    set_replay_playing(false);
  } else {
    r.index = sample_at(r.t, r.t_now);
  }
  show_replay_position();
}

function step_replay(delta) {
  if (!model.replay) return;
  set_replay_playing(false);
  set_replay_index(model.replay.index + delta);
}

ui.replay_play.addEventListener('click', () => { if (model.replay) set_replay_playing(!model.replay.playing); });
ui.replay_seek.addEventListener('input', () => {
  const r = model.replay;
  if (!r) return;
  set_replay_index(Number(ui.replay_seek.value));
  r.last_ms = performance.now();
});
ui.replay_speed.addEventListener('change', () => { if (model.replay) model.replay.last_ms = performance.now(); });
ui.replay_close.addEventListener('click', leave_replay);
ui.runs_refresh.addEventListener('click', () => { if (model.log !== null) request_runs(); });

// ---------- controls ----------
// The ship's limits from hello: the sliders never offer what the server would refuse. The rudder
// limit (rad) is rounded down to the slider's 0.5° step so that 0° stays on the scale.
function set_limits(ship) {
  if (finite(ship.rudder_max_rad) && ship.rudder_max_rad > 0) {
    const m = Math.floor(ship.rudder_max_rad / deg * 2 + 1e-6) / 2;
    ui.rudder.min = String(-m); ui.rudder.max = String(m);
    const ticks = ui.rudder.parentElement.querySelectorAll('.ticks span');
    ticks[0].textContent = '−' + m + '°'; ticks[2].textContent = '+' + m + '°';
  }
  if (finite(ship.rpm_min) && finite(ship.rpm_max) && ship.rpm_max > ship.rpm_min) {
    ui.rpm.min = String(Math.ceil(ship.rpm_min / 10) * 10); ui.rpm.max = String(Math.floor(ship.rpm_max / 10) * 10);
    const ticks = ui.rpm.parentElement.querySelectorAll('.ticks span');
    ticks[0].textContent = ui.rpm.min; ticks[1].textContent = String((Number(ui.rpm.min) + Number(ui.rpm.max)) / 2);
    ticks[2].textContent = ui.rpm.max + ' rpm';
  }
  show_slider_values();
}

function show_slider_values() {
  const r = Number(ui.rudder.value), n = Number(ui.rpm.value);
  ui.rudder_out.textContent = (r > 0 ? '+' : '') + r.toFixed(1) + '°';
  ui.rpm_out.textContent = n.toFixed(0) + ' rpm';
  ui.rudder.setAttribute('aria-valuetext', r.toFixed(1) + ' degrees');
  ui.rpm.setAttribute('aria-valuetext', n.toFixed(0) + ' rpm');
}

function manual_message() {
  return {type: 'manual', vessel: model.selected, rudder: Number(ui.rudder.value) * deg, rpm: Number(ui.rpm.value)};
}

function set_mode(mode, tell_server) {
  model.mode = mode;
  for (const el of document.querySelectorAll('input[name=mode]')) el.checked = el.value === mode;
  document.body.dataset.mode = mode;
  if (tell_server) model.steering = mode === 'manual';
  if (tell_server && model.selected) send({type: 'takeover', vessel: model.selected, mode});
  if (model.steering && model.selected) send(manual_message());
}

function user_moved_slider() {
  model.last_user_input_ms = performance.now();
  show_slider_values();
  if (model.mode === 'manual') model.steering = true;
  if (model.steering && model.selected) send(manual_message());
}
ui.rudder.addEventListener('input', user_moved_slider);
ui.rpm.addEventListener('input', user_moved_slider);
for (const el of document.querySelectorAll('input[name=mode]')) {
  // click, not change: choosing the mode already shown (the server's) still takes over.
  el.addEventListener('click', () => { if (el.checked) set_mode(el.value, true); });
}
ui.vessel.addEventListener('change', () => {
  model.selected = ui.vessel.value;
  for (const a of Object.values(model.series)) a.length = 0;
});

// The dead-man on the server needs a steady stream while this page steers.
setInterval(() => { if (model.steering && model.selected) send(manual_message()); }, manual_period_ms);

function nudge(slider, delta) {
  slider.value = String(Number(slider.value) + delta);
  user_moved_slider();
}

document.addEventListener('keydown', (ev) => {
  const t = ev.target;
  // Escape leaves a replay from anywhere but a menu (where it closes the menu).
  if (ev.key === 'Escape' && model.replay && !(t instanceof HTMLSelectElement)) { leave_replay(); ev.preventDefault(); return; }
  // A focused slider, field or menu handles its own keys; radios keep their arrows.
  const own = t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement ||
    (t instanceof HTMLInputElement && t.type !== 'checkbox' && (t.type !== 'radio' || ev.key.startsWith('Arrow')));
  if (own) return;
  switch (ev.key) {
  case 'ArrowLeft': nudge(ui.rudder, -1); break;
  case 'ArrowRight': nudge(ui.rudder, +1); break;
  case 'ArrowUp': nudge(ui.rpm, +50); break;
  case 'ArrowDown': nudge(ui.rpm, -50); break;
  case '+': case '=': zoom(1.25); break;
  case '-': case '_': zoom(1 / 1.25); break;
  case 'f': case 'F': ui.follow.checked = !ui.follow.checked; break;
  case '0': fit(); break;
  // Replay keys, with the map focused: Space plays or pauses, , and . step one sample.
  case ' ':
    if (!model.replay || t !== ui.map) return;
    set_replay_playing(!model.replay.playing); break;
  case ',': if (!model.replay || t !== ui.map) return; step_replay(-1); break;
  case '.': if (!model.replay || t !== ui.map) return; step_replay(+1); break;
  default: return;
  }
  ev.preventDefault();
});

document.getElementById('run-form').addEventListener('submit', (ev) => {
  ev.preventDefault();
  const x = Number(document.getElementById('start-x').value);
  const y = Number(document.getElementById('start-y').value);
  const psi = Number(document.getElementById('start-psi').value) * deg;
  if (![x, y, psi].every(Number.isFinite)) { ui.error.textContent = 'Start: x, y and ψ must be numbers'; return; }
  // Warp: simulated seconds per wall second; an empty field is the default 1.
  const warp = ui.warp.value.trim() === '' ? 1 : Number(ui.warp.value);
  if (!(Number.isFinite(warp) && warp >= 0.1 && warp <= 100)) { ui.error.textContent = 'Start: warp must be 0.1 to 100'; return; }
  ui.error.textContent = '';
  send({type: 'start', vessel: model.selected, x, y, psi, condition: document.getElementById('start-condition').value, warp});
});
document.getElementById('stop').addEventListener('click', () => send({type: 'stop', vessel: model.selected}));
// Reset restarts the run from its start; the server puts the manual command back to rudder 0,
// rpm 0, inactive, so this page stops streaming until its person steers again.
document.getElementById('reset').addEventListener('click', () => {
  if (!model.selected) { ui.error.textContent = 'Reset: no vessel'; return; }
  ui.error.textContent = '';
  model.steering = false;
  ui.rudder.value = '0'; ui.rpm.value = '0'; // a range input clamps 0 rpm to its minimum
  show_slider_values();
  send({type: 'reset', vessel: model.selected});
});

// ---------- map: pan, zoom, follow ----------
function zoom(factor, px, py) {
  const c = ui.map;
  const w = c.clientWidth, h = c.clientHeight;
  px = px === undefined ? w / 2 : px; py = py === undefined ? h / 2 : py;
  // Keep the harbour point under (px, py) fixed.
  const [x, y] = to_world(px, py);
  view.scale = Math.min(200, Math.max(0.2, view.scale * factor));
  view.cx = x + (py - h / 2) / view.scale;
  view.cy = y - (px - w / 2) / view.scale;
}
// Frame the selected boat and the berth together, with a margin of a ship length all round.
function fit() {
  const pts = [];
  const r = model.replay;
  if (r) {
    // A replay: its whole track and its berth.
    if (r.goal) pts.push([r.goal.x, r.goal.y]);
    let x_lo = Infinity, x_hi = -Infinity, y_lo = Infinity, y_hi = -Infinity;
    for (let i = 0; i < r.x.length; i += 1) {
      x_lo = Math.min(x_lo, r.x[i]); x_hi = Math.max(x_hi, r.x[i]); y_lo = Math.min(y_lo, r.y[i]); y_hi = Math.max(y_hi, r.y[i]);
    }
    pts.push([x_lo, y_lo], [x_hi, y_hi]);
  } else {
    const v = model.vessels.get(model.selected), b = model.goal;
    pts.push([b.x, b.y]);
    if (v && v.state) pts.push([v.state.x, v.state.y]);
  }
  const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
  const m = 2 * model.ship.length_m;
  const span_x = Math.max(...xs) - Math.min(...xs) + 2 * m, span_y = Math.max(...ys) - Math.min(...ys) + 2 * m;
  view.cx = (Math.max(...xs) + Math.min(...xs)) / 2; view.cy = (Math.max(...ys) + Math.min(...ys)) / 2;
  view.scale = Math.max(0.2, Math.min(200, ui.map.clientHeight / span_x, ui.map.clientWidth / span_y));
  ui.follow.checked = false;
}
document.getElementById('fit').addEventListener('click', fit);
document.getElementById('zoom-in').addEventListener('click', () => zoom(1.25));
document.getElementById('zoom-out').addEventListener('click', () => zoom(1 / 1.25));
ui.map.addEventListener('wheel', (ev) => {
  ev.preventDefault();
  const r = ui.map.getBoundingClientRect();
  zoom(Math.exp(-ev.deltaY * 0.0015), ev.clientX - r.left, ev.clientY - r.top);
}, {passive: false});

const pointers = new Map();
let pinch_dist = 0;
ui.map.addEventListener('pointerdown', (ev) => {
  ui.map.setPointerCapture(ev.pointerId);
  pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
  if (pointers.size === 2) { const [a, b] = [...pointers.values()]; pinch_dist = Math.hypot(a[0] - b[0], a[1] - b[1]); }
});
ui.map.addEventListener('pointermove', (ev) => {
  const prev = pointers.get(ev.pointerId);
  if (!prev) return;
  if (pointers.size === 1) {
    ui.follow.checked = false; // a drag takes the view away from the boat
    view.cx += (ev.clientY - prev[1]) / view.scale;
    view.cy -= (ev.clientX - prev[0]) / view.scale;
  }
  pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
    if (pinch_dist > 0) zoom(d / pinch_dist);
    pinch_dist = d;
  }
});
const end_pointer = (ev) => { pointers.delete(ev.pointerId); pinch_dist = 0; };
ui.map.addEventListener('pointerup', end_pointer);
ui.map.addEventListener('pointercancel', end_pointer);

// Canvas pixel (CSS px) ↔ harbour (x north, y east).
function to_screen(x, y) {
  const w = ui.map.clientWidth, h = ui.map.clientHeight;
  return [w / 2 + (y - view.cy) * view.scale, h / 2 - (x - view.cx) * view.scale];
}
function to_world(px, py) {
  const w = ui.map.clientWidth, h = ui.map.clientHeight;
  return [view.cx - (py - h / 2) / view.scale, view.cy + (px - w / 2) / view.scale];
}

// Colours from the style sheet, read once per colour scheme: getComputedStyle on every draw would
// make the browser recompute the page's style each frame.
const css_cache = new Map();
window.matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => { css_cache.clear(); schedule(); });
function css(name) {
  let v = css_cache.get(name);
  if (v === undefined) {
    v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
    css_cache.set(name, v);
  }
  return v;
}
// DOM writes of the per-frame paths only when the value changed, so an unchanged panel is not
// laid out and painted again.
function set_text(el, text) { if (el.textContent !== text) el.textContent = text; }
function set_data(el, key, value) { if (el.dataset[key] !== value) el.dataset[key] = value; }

function fit_canvas(c) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(c.clientWidth * dpr), h = Math.round(c.clientHeight * dpr);
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  return g;
}

function nice_step(span_m) {
  const raw = span_m / 8, p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (raw <= m * p) return m * p;
  return 10 * p;
}

// Outline of a hull in body axes (x0 forward, y0 starboard), metres, pointed bow.
function hull(length, beam) {
  const l = length / 2, b = beam / 2;
  return [[l, 0], [l * 0.55, b], [-l, b], [-l, -b], [l * 0.55, -b]];
}

// Body point (forward, starboard) of a vessel at (x, y, psi) → harbour (x north, y east).
function body_to_harbour(x, y, psi, f, s) {
  return [x + f * Math.cos(psi) - s * Math.sin(psi), y + f * Math.sin(psi) + s * Math.cos(psi)];
}

function draw_polygon(g, pts, x, y, psi) {
  g.beginPath();
  pts.forEach(([f, s], i) => {
    const [hx, hy] = body_to_harbour(x, y, psi, f, s);
    const [px, py] = to_screen(hx, hy);
    if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
  });
  g.closePath();
}

function vessel_age_s(v, now) {
  if (!v.state) return Infinity;
  return (finite(v.state.age_s) ? v.state.age_s : 0) + (now - v.received_ms) / 1000;
}

function draw_map(now) {
  const c = ui.map, g = fit_canvas(c);
  const w = c.clientWidth, h = c.clientHeight;
  if (!(view.scale > 0)) view.scale = Math.max(0.2, Math.min(w, h) / 100);
  const r = model.replay;
  const sel = model.vessels.get(model.selected);
  if (ui.follow.checked) {
    if (r) { view.cx = r.x[r.index]; view.cy = r.y[r.index]; } else if (sel && sel.state) { view.cx = sel.state.x; view.cy = sel.state.y; }
  }
  g.clearRect(0, 0, w, h);

  // Grid with labels every nice step; x labels on the left edge, y labels at the bottom.
  const step = nice_step(Math.max(w, h) / view.scale);
  const [x_top, y_left] = to_world(0, 0), [x_bottom, y_right] = to_world(w, h);
  g.strokeStyle = css('--grid'); g.fillStyle = css('--grid-label'); g.lineWidth = 1;
  g.font = '11px system-ui, sans-serif';
  for (let x = Math.ceil(x_bottom / step) * step; x <= x_top; x += step) {
    const [, py] = to_screen(x, 0);
    g.beginPath(); g.moveTo(0, py); g.lineTo(w, py); g.stroke();
    g.fillText('x ' + +x.toFixed(3) + ' m', 4, py - 3);
  }
  for (let y = Math.ceil(y_left / step) * step; y <= y_right; y += step) {
    const [px] = to_screen(0, y);
    g.beginPath(); g.moveTo(px, 0); g.lineTo(px, h); g.stroke();
    g.fillText('y ' + +y.toFixed(3), px + 3, h - 4);
  }
  // North arrow.
  g.fillStyle = css('--fg');
  g.beginPath(); g.moveTo(w - 24, 60); g.lineTo(w - 30, 76); g.lineTo(w - 18, 76); g.closePath(); g.fill();
  g.fillText('N', w - 28, 90);

  // Berth: the live goal, or the replay's own (none if it logged none).
  const b = r ? r.goal : model.goal;
  if (b) {
    draw_berth(g, b);
    const [bpx, bpy] = to_screen(b.x, b.y);
    set_data(c, 'berthPx', bpx.toFixed(1)); set_data(c, 'berthPy', bpy.toFixed(1));
  } else {
    delete c.dataset.berthPx; delete c.dataset.berthPy;
  }

  if (r) draw_replay(g, c, r); else draw_live_vessels(g, c, now);

  // Waves of the replay, or of the selected vessel's newest run.
  const info = model.run_info.get(model.selected);
  const waves = r ? r.waves : info ? info.waves : null;
  if (waves) {
    draw_waves(g, waves);
    set_data(c, 'waveDir', compass_deg(waves.direction_rad, 1));
  } else {
    delete c.dataset.waveDir;
  }
  set_data(c, 'scale', view.scale.toFixed(3));
}

// The tolerance box is ±tolerance·|x_T| north and ±tolerance·|y_T| east, and the berth outline is
// the ship's own footprint at the berth heading.
function draw_berth(g, b) {
  const tx = b.tolerance * Math.abs(b.x), ty = b.tolerance * Math.abs(b.y);
  const [bx0, by0] = to_screen(b.x + tx, b.y - ty), [bx1, by1] = to_screen(b.x - tx, b.y + ty);
  g.fillStyle = css('--tol'); g.fillRect(bx0, by0, bx1 - bx0, by1 - by0);
  g.strokeStyle = css('--berth'); g.setLineDash([6, 4]); g.strokeRect(bx0, by0, bx1 - bx0, by1 - by0); g.setLineDash([]);
  g.lineWidth = 2;
  draw_polygon(g, hull(model.ship.length_m, model.ship.beam_m), b.x, b.y, b.psi); g.stroke();
  g.lineWidth = 1;
  const [lx, ly] = to_screen(b.x, b.y + ty);
  g.fillStyle = css('--berth'); g.fillText('berth', lx + 4, ly);
}

// Below a few pixels the hull would vanish: it is drawn at least 12 px long.
function draw_hull(g, x, y, psi, colour) {
  const k = Math.max(1, 12 / (model.ship.length_m * view.scale));
  draw_polygon(g, hull(model.ship.length_m * k, model.ship.beam_m * k), x, y, psi);
  g.fillStyle = colour; g.fill();
}

// Vessels: trail, hull to scale. The selected one in the boat colour.
function draw_live_vessels(g, c, now) {
  for (const [name, v] of model.vessels) {
    if (!v.state) continue;
    const stale = vessel_age_s(v, now) > stale_after_s;
    const colour = stale ? css('--stale') : name === model.selected ? css('--boat') : css('--other');
    if (v.trail.length > 1) {
      g.strokeStyle = stale ? css('--stale') : name === model.selected ? css('--trail') : css('--other');
      g.beginPath();
      v.trail.forEach(([x, y], i) => { const [px, py] = to_screen(x, y); if (i === 0) g.moveTo(px, py); else g.lineTo(px, py); });
      g.stroke();
    }
    const s = v.state;
    draw_hull(g, s.x, s.y, s.psi, colour);
    const [px, py] = to_screen(s.x, s.y);
    g.fillStyle = css('--fg');
    g.fillText(name + (stale ? ' (stale, ' + fmt_age(vessel_age_s(v, now)) + ' old)' : ''), px + 10, py - 10);
    if (name === model.selected) {
      set_data(c, 'boatX', s.x.toFixed(3)); set_data(c, 'boatY', s.y.toFixed(3)); set_data(c, 'boatPsi', s.psi.toFixed(4));
      set_data(c, 'boatPx', px.toFixed(1)); set_data(c, 'boatPy', py.toFixed(1));
      set_data(c, 'trail', String(v.trail.length));
    }
  }
}

// A polyline through samples i0..i1 of a replay, through at most track_points_max of them (every
// k-th, always ending at i1).
function replay_path(g, r, i0, i1) {
  const k = Math.max(1, Math.ceil((i1 - i0 + 1) / track_points_max));
  g.beginPath();
  let first = true;
  for (let i = i0; ; i = Math.min(i1, i + k)) {
    const [px, py] = to_screen(r.x[i], r.y[i]);
    if (first) g.moveTo(px, py); else g.lineTo(px, py);
    first = false;
    if (i >= i1) break;
  }
}

// The replayed run: its whole track faint, the trail to the current sample, the boat there.
function draw_replay(g, c, r) {
  const n = r.t.length, i = r.index;
  if (n > 1) {
    g.strokeStyle = css('--replay-track'); g.lineWidth = 3;
    replay_path(g, r, 0, n - 1); g.stroke();
    if (i > 0) { g.strokeStyle = css('--replay-trail'); g.lineWidth = 2; replay_path(g, r, 0, i); g.stroke(); }
    g.lineWidth = 1;
  }
  const x = r.x[i], y = r.y[i], psi = r.psi[i];
  draw_hull(g, x, y, psi, css('--replay'));
  const [px, py] = to_screen(x, y);
  g.fillStyle = css('--fg');
  g.fillText(r.vessel + ' run ' + r.run_id + ' (replay)', px + 10, py - 10);
  const d = c.dataset;
  d.replayIndex = String(i); d.replayX = x.toFixed(3); d.replayY = y.toFixed(3); d.replayPsi = psi.toFixed(4);
  d.replayPx = px.toFixed(1); d.replayPy = py.toFixed(1);
}

// Top left: an arrow the way the waves travel (towards; north up, east right) and its label.
function draw_waves(g, w) {
  const label = waves_label(w);
  g.font = '12px system-ui, sans-serif';
  const box_w = 52 + g.measureText(label).width + 10, box_h = 44, x0 = 8, y0 = 8;
  g.fillStyle = css('--panel'); g.strokeStyle = css('--line');
  g.fillRect(x0, y0, box_w, box_h); g.strokeRect(x0 + 0.5, y0 + 0.5, box_w - 1, box_h - 1);
  const cx = x0 + 24, cy = y0 + box_h / 2, len = 16; // arrow centre and half length (px)
  // Screen direction of a heading: east is +px, north is −py.
  const ex = Math.sin(w.direction_rad), ey = -Math.cos(w.direction_rad);
  const tip_x = cx + ex * len, tip_y = cy + ey * len;
  g.strokeStyle = css('--wave'); g.fillStyle = css('--wave'); g.lineWidth = 2.5;
  g.beginPath(); g.moveTo(cx - ex * len, cy - ey * len); g.lineTo(cx + ex * (len - 8), cy + ey * (len - 8)); g.stroke();
  g.lineWidth = 1;
  // Arrow head: two corners 12 px back from the tip, 7 px either side.
  g.beginPath(); g.moveTo(tip_x, tip_y);
  g.lineTo(tip_x - ex * 12 - ey * 7, tip_y - ey * 12 + ex * 7);
  g.lineTo(tip_x - ex * 12 + ey * 7, tip_y - ey * 12 - ex * 7);
  g.closePath(); g.fill();
  g.fillStyle = css('--fg');
  g.fillText(label, x0 + 52, cy + 4);
  g.font = '11px system-ui, sans-serif';
}

function fmt_age(a) { return !Number.isFinite(a) ? 'no data' : a < 10 ? a.toFixed(1) + ' s' : a.toFixed(0) + ' s'; }

function update_lists(now) {
  // Vessel list with each one's data age.
  const names = [...model.vessels.keys()];
  while (ui.vessels.children.length > names.length) ui.vessels.lastChild.remove();
  names.forEach((name, i) => {
    let li = ui.vessels.children[i];
    if (!li) { li = document.createElement('li'); ui.vessels.appendChild(li); }
    const v = model.vessels.get(name), age = vessel_age_s(v, now);
    set_data(li, 'vessel', name);
    set_data(li, 'stale', String(age > stale_after_s));
    set_data(li, 'age', Number.isFinite(age) ? age.toFixed(2) : '');
    set_text(li, name + ': ' + (v.state ? v.state.source || '' : '') + ', age ' + fmt_age(age));
  });

  const out = document.getElementById('st-outcome');
  const r = model.replay;
  if (r) {
    // The replay at its current sample, and the outcome it logged.
    const i = r.index;
    show_docking({x: r.x[i], y: r.y[i], psi: r.psi[i], t: r.t[i]}, r.goal);
    set_text(out, (r.outcome || 'no outcome') + ' (logged)');
    set_data(out, 'kind', r.outcome || '');
  } else {
    const v = model.vessels.get(model.selected);
    if (v && v.state) show_docking(v.state, model.goal);
    const ev = model.outcome.get(model.selected);
    set_text(out, ev ? ev.kind + (ev.reason ? ' (' + ev.reason + ')' : '') + (finite(ev.t) ? ' at ' + ev.t.toFixed(1) + ' s' : '') : 'running');
    set_data(out, 'kind', ev ? ev.kind : '');
  }
  for (const el of document.querySelectorAll('#mode input')) if (el.disabled !== !model.selected) el.disabled = !model.selected;

  // The selected vessel's newest run, as its START said.
  const info = model.run_info.get(model.selected);
  const text = info ? 'Run ' + (info.run_id !== null ? info.run_id : '?') + ': ' +
    (info.waves ? waves_label(info.waves) : info.condition || '?') + (info.mode ? ', ' + info.mode : '') +
    (info.warp !== null ? ', warp ' + info.warp : '') + (info.commander ? ', by ' + info.commander : '') : '';
  if (ui.run_info.textContent !== text) ui.run_info.textContent = text;
}

// Distance to the berth (m), heading error ψ − ψ_T wrapped to ±180°, and the run's time t (s).
function show_docking(s, b) {
  if (b) {
    const dist = Math.hypot(s.x - b.x, s.y - b.y);
    let e = (s.psi - b.psi) / deg;
    e = ((e + 180) % 360 + 360) % 360 - 180;
    set_text(document.getElementById('st-dist'), dist.toFixed(1) + ' m');
    set_text(document.getElementById('st-head'), (e > 0 ? '+' : '') + e.toFixed(1) + '°');
  } else {
    set_text(document.getElementById('st-dist'), '–');
    set_text(document.getElementById('st-head'), '–');
  }
  set_text(document.getElementById('st-time'), finite(s.t) ? s.t.toFixed(1) + ' s' : '–');
}

// ---------- command plots ----------
// `series`: name → [{t s, rudder rad, rpm}], drawn in `colours`; the window ends at t_end (s).
function draw_plot(canvas, series, colours, t_end, field, scale, lo, hi, unit) {
  const g = fit_canvas(canvas);
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const left = 44, right = 8, top = 6, bottom = 18;
  g.clearRect(0, 0, w, h);
  // The first minute of a run is shown from its start, then the window slides.
  const t0 = Number.isFinite(t_end) ? Math.max(0, t_end - series_window_s) : 0;
  const X = (t) => left + (t - t0) / series_window_s * (w - left - right);
  const Y = (v) => top + (hi - v) / (hi - lo) * (h - top - bottom);
  g.strokeStyle = css('--line'); g.fillStyle = css('--muted'); g.font = '11px system-ui, sans-serif';
  for (const v of [lo, (lo + hi) / 2, hi]) {
    g.beginPath(); g.moveTo(left, Y(v)); g.lineTo(w - right, Y(v)); g.stroke();
    g.fillText(v.toFixed(0) + unit, 2, Y(v) + 4);
  }
  for (let k = 0; k <= 60; k += 10) g.fillText((t0 + k).toFixed(0) + ' s', X(t0 + k) - 10, h - 4);
  for (const [src, a] of Object.entries(series)) {
    g.strokeStyle = colours[src]; g.lineWidth = 2; g.beginPath();
    let pen = false;
    for (const p of a) {
      const v = p[field] * scale;
      if (!Number.isFinite(v)) { pen = false; continue; }
      const yy = Y(Math.min(hi, Math.max(lo, v)));
      if (pen) g.lineTo(X(p.t), yy); else g.moveTo(X(p.t), yy);
      pen = true;
    }
    g.stroke(); g.lineWidth = 1;
    canvas.dataset['samples' + src[0].toUpperCase() + src.slice(1)] = String(a.length);
  }
}

function draw_plots() {
  let series, colours, t_end;
  const r = model.replay;
  if (r) {
    // A replay: its logged commands (whoever gave them) over the 60 s up to the current sample.
    const i1 = r.index, t0 = r.t_now - series_window_s;
    let i0 = sample_at(r.t, t0);
    if (r.t[i0] < t0) i0 += 1;
    const logged = [];
    for (let i = i0; i <= i1; i += 1) logged.push({t: r.t[i], rudder: r.rudder[i], rpm: r.rpm[i]});
    series = {logged}; colours = {logged: css('--replay')}; t_end = r.t_now;
  } else {
    series = model.series; colours = {manual: css('--manual'), ann: css('--ann'), pilot: css('--pilot')};
    t_end = -Infinity;
    for (const a of Object.values(series)) if (a.length) t_end = Math.max(t_end, a[a.length - 1].t);
  }
  draw_plot(ui.plot_rudder, series, colours, t_end, 'rudder', 1 / deg, -35, 35, '°');
  draw_plot(ui.plot_rpm, series, colours, t_end, 'rpm', 1, 0, 2000, '');
}

// When the page draws. A person's input (and a replay playing) redraws at the next display frame;
// data from the server redraws the map at most 10 times a second and the plots and lists 4 times
// (the boat moves a pixel or two between map frames, a plot column spans 0.1 s), and nothing
// at all is drawn while nothing changes but the data ages, which are redrawn 4 times a second.
// In a headless chromium on the test machine a page drawing at every display refresh took a third
// of a core; a page left open beside a lockstep campaign on a small machine should leave the
// campaign its CPU.
const map_period_ms = 100;
const panel_period_ms = 250;
let input_dirty = true; // a person did something: redraw everything now
let data_dirty = true; // the server sent something: redraw when due
let frame_asked = false;
let later = null; // a timer for the next due redraw of data
const last_ms = {map: -Infinity, panels: -Infinity};
function ask_frame() {
  if (!frame_asked) { frame_asked = true; requestAnimationFrame(frame); }
}
function schedule() { input_dirty = true; ask_frame(); }
function data_arrived() { data_dirty = true; ask_frame(); }
for (const type of ['pointerdown', 'pointermove', 'pointerup', 'wheel', 'keydown', 'input', 'change', 'click', 'resize']) {
  window.addEventListener(type, schedule, {capture: true, passive: true});
}
// The data ages (and a vessel going stale) change without any message.
setInterval(() => { data_dirty = true; ask_frame(); }, panel_period_ms);

function frame() {
  frame_asked = false;
  const now = performance.now();
  const playing = model.replay && model.replay.playing;
  const all = input_dirty || playing;
  const map_due = all || (data_dirty && now - last_ms.map >= map_period_ms);
  const panels_due = all || (data_dirty && now - last_ms.panels >= panel_period_ms);
  if (map_due || panels_due) tick_replay(now);
  if (map_due) { draw_map(now); last_ms.map = now; }
  if (panels_due) { update_lists(now); draw_plots(); last_ms.panels = now; }
  input_dirty = false;
  if (map_due && panels_due) data_dirty = false;
  if (playing) { ask_frame(); return; }
  if (data_dirty && later === null) {
    // Data is waiting for its period: come back when the sooner of the two is due.
    const wait = Math.max(0, Math.min(last_ms.map + map_period_ms, last_ms.panels + panel_period_ms) - now);
    later = setTimeout(() => { later = null; ask_frame(); }, wait);
  }
}

show_slider_values();
set_mode('ann', false);
set_replay_playing(false);
connect();
schedule();
