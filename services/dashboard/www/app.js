// harbour dashboard page. Plain JS and Canvas, no build step, nothing fetched from elsewhere.
// Frames: harbour x north (up on the map), y east (right), metres; psi in rad from north towards
// east; rudder in rad on the wire, degrees on the sliders; rpm in rev/min.
'use strict';

const deg = Math.PI / 180;
const stale_after_s = 1.0; // data older than this (server age + time since it arrived) is stale
const series_window_s = 60.0; // width of the command plots, in the commands' own time t (s)
const manual_period_ms = 100; // manual commands at 10 Hz; the server's dead-man allows 1 s
const trail_max = 3000; // points kept per vessel (a 20 Hz feed: 150 s)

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
};

// View: the harbour point at the canvas centre (m) and the scale in pixels per metre; the scale is
// chosen at the first frame so that about 100 m of harbour, start to berth, fits the map.
const view = {cx: 40, cy: 20, scale: 0};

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
  switch (msg.type) {
  case 'hello':
    if (msg.ship && finite(msg.ship.length_m) && finite(msg.ship.beam_m)) {
      model.ship = {length_m: msg.ship.length_m, beam_m: msg.ship.beam_m};
    }
    if (msg.ship) set_limits(msg.ship);
    if (Array.isArray(msg.vessels)) msg.vessels.forEach((n) => { if (typeof n === 'string') vessel_entry(n); });
    break;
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
    if (msg.kind === 'STARTED') model.outcome.delete(msg.vessel); else model.outcome.set(msg.vessel, msg);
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
    break;
  default:
    break;
  }
}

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
  ui.error.textContent = '';
  send({type: 'start', vessel: model.selected, x, y, psi, condition: document.getElementById('start-condition').value});
});
document.getElementById('stop').addEventListener('click', () => send({type: 'stop', vessel: model.selected}));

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
  const v = model.vessels.get(model.selected), b = model.goal;
  const pts = [[b.x, b.y]];
  if (v && v.state) pts.push([v.state.x, v.state.y]);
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

function css(name) { return getComputedStyle(document.documentElement).getPropertyValue(name).trim(); }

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
  const sel = model.vessels.get(model.selected);
  if (ui.follow.checked && sel && sel.state) { view.cx = sel.state.x; view.cy = sel.state.y; }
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

  // Berth: the tolerance box is ±tolerance·|x_T| north and ±tolerance·|y_T| east, and the
  // berth outline is the ship's own footprint at the berth heading.
  const b = model.goal;
  const tx = b.tolerance * Math.abs(b.x), ty = b.tolerance * Math.abs(b.y);
  const [bx0, by0] = to_screen(b.x + tx, b.y - ty), [bx1, by1] = to_screen(b.x - tx, b.y + ty);
  g.fillStyle = css('--tol'); g.fillRect(bx0, by0, bx1 - bx0, by1 - by0);
  g.strokeStyle = css('--berth'); g.setLineDash([6, 4]); g.strokeRect(bx0, by0, bx1 - bx0, by1 - by0); g.setLineDash([]);
  g.lineWidth = 2;
  draw_polygon(g, hull(model.ship.length_m, model.ship.beam_m), b.x, b.y, b.psi); g.stroke();
  g.lineWidth = 1;
  const [bpx, bpy] = to_screen(b.x, b.y);
  c.dataset.berthPx = bpx.toFixed(1); c.dataset.berthPy = bpy.toFixed(1);
  const [lx, ly] = to_screen(b.x, b.y + ty);
  g.fillStyle = css('--berth'); g.fillText('berth', lx + 4, ly);

  // Vessels: trail, hull to scale, heading line. The selected one in the boat colour.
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
    // Below a few pixels the hull would vanish: draw it at least 12 px long.
    const k = Math.max(1, 12 / (model.ship.length_m * view.scale));
    draw_polygon(g, hull(model.ship.length_m * k, model.ship.beam_m * k), s.x, s.y, s.psi);
    g.fillStyle = colour; g.fill();
    const [px, py] = to_screen(s.x, s.y);
    g.fillStyle = css('--fg');
    g.fillText(name + (stale ? ' (stale, ' + fmt_age(vessel_age_s(v, now)) + ' old)' : ''), px + 10, py - 10);
    if (name === model.selected) {
      c.dataset.boatX = s.x.toFixed(3); c.dataset.boatY = s.y.toFixed(3); c.dataset.boatPsi = s.psi.toFixed(4);
      c.dataset.boatPx = px.toFixed(1); c.dataset.boatPy = py.toFixed(1);
      c.dataset.trail = String(v.trail.length);
    }
  }
  c.dataset.scale = view.scale.toFixed(3);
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
    li.dataset.vessel = name;
    li.dataset.stale = String(age > stale_after_s);
    li.dataset.age = Number.isFinite(age) ? age.toFixed(2) : '';
    li.textContent = name + ': ' + (v.state ? v.state.source || '' : '') + ', age ' + fmt_age(age);
  });

  const v = model.vessels.get(model.selected);
  const b = model.goal;
  if (v && v.state) {
    const s = v.state;
    const dist = Math.hypot(s.x - b.x, s.y - b.y);
    let e = (s.psi - b.psi) / deg;
    e = ((e + 180) % 360 + 360) % 360 - 180;
    document.getElementById('st-dist').textContent = dist.toFixed(1) + ' m';
    document.getElementById('st-head').textContent = (e > 0 ? '+' : '') + e.toFixed(1) + '°';
    document.getElementById('st-time').textContent = finite(s.t) ? s.t.toFixed(1) + ' s' : '–';
  }
  const ev = model.outcome.get(model.selected);
  const out = document.getElementById('st-outcome');
  out.textContent = ev ? ev.kind + (ev.reason ? ' (' + ev.reason + ')' : '') + (finite(ev.t) ? ' at ' + ev.t.toFixed(1) + ' s' : '') : 'running';
  out.dataset.kind = ev ? ev.kind : '';
  for (const el of document.querySelectorAll('#mode input')) el.disabled = !model.selected;
}

// ---------- command plots ----------
function draw_plot(canvas, field, scale, lo, hi, unit) {
  const g = fit_canvas(canvas);
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const left = 44, right = 8, top = 6, bottom = 18;
  g.clearRect(0, 0, w, h);
  let t_end = -Infinity;
  for (const a of Object.values(model.series)) if (a.length) t_end = Math.max(t_end, a[a.length - 1].t);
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
  const colours = {manual: css('--manual'), ann: css('--ann'), pilot: css('--pilot')};
  for (const [src, a] of Object.entries(model.series)) {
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

function frame() {
  const now = performance.now();
  draw_map(now);
  update_lists(now);
  draw_plot(ui.plot_rudder, 'rudder', 1 / deg, -35, 35, '°');
  draw_plot(ui.plot_rpm, 'rpm', 1, 0, 2000, '');
  requestAnimationFrame(frame);
}

show_slider_values();
set_mode('ann', false);
connect();
requestAnimationFrame(frame);
