// heave monitor's page (docs/monitor.md §4): listens to /events (Server-Sent Events) and draws the
// run with plain SVG, so it works offline and needs nothing but this file.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const PLOT = { w: 640, h: 260, left: 52, right: 10, top: 10, bottom: 28 };
const COLORS = { reward: '#555', avg: '#d9730d', best: '#2e7d32', prime: '#bbb', policy: '#1f5fbf',
                 measured: '#c62828', speed: '#6a1b9a' };

const run = { reward: [], avg: [], best: [], speed: [], priming: [], counts: null, policy: null, period: null,
              status: null, lastSeq: null, lastT: 0 };
let dirty = false;
let updates = 0;

const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 4) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(digits));
function setValue(id, v, digits) {  // the text rounds; data-value keeps every digit for tests and tools
  const el = $(id);
  el.textContent = fmt(v, digits);
  el.dataset.value = v === null || v === undefined ? '' : String(v);
}
function duration(s) {
  if (!Number.isFinite(s)) return '–';
  const t = Math.round(s), h = Math.floor(t / 3600), m = Math.floor((t % 3600) / 60), r = t % 60;
  return (h > 0 ? h + ':' + String(m).padStart(2, '0') : m) + ':' + String(r).padStart(2, '0');
}

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function niceTicks(lo, hi, n) {
  const span = hi - lo || 1, raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((f) => f * mag).find((s) => s >= raw);
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(v);
  return ticks;
}

// series: [{x: [...], y: [...], color, dots?, width?}]; nulls break a line.
function drawChart(svg, series, xlabel) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  let xs = [], ys = [];
  for (const s of series) {
    s.x.forEach((x, i) => { const y = s.y[i]; if (Number.isFinite(y)) { xs.push(x); ys.push(y); } });
  }
  if (xs.length === 0) {
    el('text', { x: PLOT.w / 2, y: PLOT.h / 2, 'text-anchor': 'middle' }, svg).textContent = 'no data yet';
    return;
  }
  let [x0, x1] = [Math.min(...xs), Math.max(...xs)], [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  if (x1 === x0) x1 = x0 + 1;
  const pad = (y1 - y0) * 0.05 || Math.abs(y0) * 0.05 || 1;
  y0 -= pad; y1 += pad;
  const W = PLOT.w - PLOT.left - PLOT.right, H = PLOT.h - PLOT.top - PLOT.bottom;
  const px = (x) => PLOT.left + ((x - x0) / (x1 - x0)) * W, py = (y) => PLOT.top + (1 - (y - y0) / (y1 - y0)) * H;
  for (const t of niceTicks(y0, y1, 5)) {
    el('line', { x1: PLOT.left, x2: PLOT.w - PLOT.right, y1: py(t), y2: py(t), class: 'grid' }, svg);
    el('text', { x: PLOT.left - 4, y: py(t) + 4, 'text-anchor': 'end' }, svg).textContent = +t.toPrecision(4);
  }
  for (const t of niceTicks(x0, x1, 6)) {
    el('text', { x: px(t), y: PLOT.h - PLOT.bottom + 14, 'text-anchor': 'middle' }, svg).textContent = +t.toPrecision(4);
  }
  el('text', { x: PLOT.w - PLOT.right, y: PLOT.h - 2, 'text-anchor': 'end' }, svg).textContent = xlabel;
  el('line', { x1: PLOT.left, x2: PLOT.left, y1: PLOT.top, y2: PLOT.h - PLOT.bottom, class: 'axis' }, svg);
  el('line', { x1: PLOT.left, x2: PLOT.w - PLOT.right, y1: PLOT.h - PLOT.bottom, y2: PLOT.h - PLOT.bottom,
               class: 'axis' }, svg);
  for (const s of series) {
    if (s.dots) {
      const g = el('g', { fill: s.color }, svg);
      s.x.forEach((x, i) => { if (Number.isFinite(s.y[i])) el('circle', { cx: px(x), cy: py(s.y[i]), r: 1.6 }, g); });
      continue;
    }
    let d = '', pen = false;
    s.x.forEach((x, i) => {
      const y = s.y[i];
      if (!Number.isFinite(y)) { pen = false; return; }
      d += (pen ? 'L' : 'M') + px(x).toFixed(1) + ',' + py(y).toFixed(1);
      pen = true;
    });
    el('path', { d, fill: 'none', stroke: s.color, 'stroke-width': s.width || 1.5, class: s.cls || '' }, svg);
  }
}

function draw() {
  dirty = false;
  // What the charts show is every update up to this count (the browser tests wait on it: the
  // counts change at once, the charts at the next animation frame).
  document.body.dataset.drawn = String(updates);
  const n = run.reward.length, x = Array.from({ length: n }, (_, i) => i + 1);
  const learn = run.reward.map((r, i) => (run.priming[i] ? null : r));
  const prime = run.reward.map((r, i) => (run.priming[i] ? r : null));
  drawChart($('chart-reward'), [
    { x, y: prime, color: COLORS.prime, dots: true }, { x, y: learn, color: COLORS.reward, dots: true },
    { x, y: run.avg, color: COLORS.avg, width: 2 }, { x, y: run.best, color: COLORS.best, width: 1.5 }], 'flap');
  drawChart($('chart-speed'), [{ x, y: run.speed, color: COLORS.speed, width: 1.2 }], 'flap');
  const wave = [];
  if (run.policy) wave.push({ x: run.policy.phase_s, y: run.policy.z_m, color: COLORS.policy, width: 2, cls: 'policy' });
  if (run.period) wave.push({ x: run.period.phase_s, y: run.period.z_m, color: COLORS.measured, width: 1.5,
                              cls: 'measured' });
  drawChart($('chart-waveform'), wave, 't [s] into the period   z [m]');
}

function showCounts(c) {
  if (!c) return;
  run.counts = c;
  run.lastSeq = c.last_seq;
  run.lastT = c.elapsed_s;
  $('flaps-done').textContent = c.learning_flaps; $('flaps-done').dataset.value = c.learning_flaps;
  $('flaps-total').textContent = c.flaps; $('flaps-total').dataset.value = c.flaps;
  $('flaps-priming').textContent = c.priming_flaps; $('flaps-priming').dataset.value = c.priming_flaps;
  $('flaps-missed').textContent = c.missed_flaps; $('flaps-missed').dataset.value = c.missed_flaps;
  $('flaps-budget').textContent = c.budget > 0 ? c.budget : '–';
  $('flaps-remaining').textContent = c.remaining === null ? '–' : c.remaining;
  $('rig-time').textContent = duration(c.rig_time_s);
}

function showLast() {
  const n = run.reward.length;
  setValue('last-reward', n ? run.reward[n - 1] : null, 4);
  setValue('speed', n ? run.speed[n - 1] : null, 4);
  const lastOf = (a) => { for (let i = a.length - 1; i >= 0; --i) if (a[i] !== null) return a[i]; return null; };
  setValue('avg-reward', lastOf(run.avg), 4);
  setValue('best-reward', lastOf(run.best), 4);
  $('last-seq').textContent = run.lastSeq === null ? '–' : run.lastSeq;
  $('elapsed').textContent = duration(run.lastT);
}

function showStatus(s) {
  if (!s) return;
  run.status = s;
  $('state').textContent = s.state_name;
  $('state').dataset.value = s.state_name;
  const f = $('fault');
  f.hidden = !s.fault_code;
  f.textContent = s.fault_code ? 'fault ' + s.fault_code + ' ' + s.fault_name + ': ' + s.fault_message : '';
  f.dataset.value = s.fault_name;
}

function addLog(line) {
  const li = document.createElement('li');
  li.className = line.kind;
  const t = document.createElement('span');
  t.className = 't';
  t.textContent = duration(line.t_s);
  li.appendChild(t);
  li.appendChild(document.createTextNode(line.text));
  const list = $('events');
  list.insertBefore(li, list.firstChild);
  while (list.childElementCount > 500) list.removeChild(list.lastChild);
}

const handlers = {
  snapshot(d) {
    const f = d.flaps;
    Object.assign(run, { reward: f.reward, avg: f.avg, best: f.best, speed: f.speed_mps, priming: f.priming,
                         policy: d.policy, period: d.period });
    $('source').textContent = d.source;
    $('events').textContent = '';
    d.log.forEach(addLog);
    showCounts(d.counts);
    showStatus(d.status);
    if (d.policy) $('policy-seq').textContent = d.policy.seq;
    if (d.period) $('period-seq').textContent = d.period.seq;
  },
  trial(d) {
    run.reward.push(d.reward); run.avg.push(d.avg); run.best.push(d.best); run.speed.push(d.speed_mps);
    run.priming.push(d.priming);
    showCounts(d.counts);
  },
  policy(d) { run.policy = d; $('policy-seq').textContent = d.seq; },
  period(d) { run.period = d; $('period-seq').textContent = d.seq; },
  status(d) { showStatus(d); },
  log(d) { addLog(d); },
};

function connect() {
  const es = new EventSource('events');
  for (const [name, fn] of Object.entries(handlers)) {
    es.addEventListener(name, (e) => {
      fn(JSON.parse(e.data));
      document.body.dataset.updates = String(++updates);
      showLast();
      if (!dirty) { dirty = true; requestAnimationFrame(draw); }
    });
  }
  es.onopen = () => { $('connection').textContent = 'live'; $('connection').className = 'badge on';
                      document.body.dataset.connected = 'true'; };
  es.onerror = () => { $('connection').textContent = 'reconnecting'; $('connection').className = 'badge off';
                       document.body.dataset.connected = 'false'; };
}

draw();
connect();
