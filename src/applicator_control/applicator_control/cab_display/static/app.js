// Cab display: draws each snapshot from /ws, sends the buttons' presses, and says when
// the data is stale or the connection is lost. No external assets.
'use strict';

const NO_DATA_S = 1.0;       // s without a snapshot: the connection is shown as lost
const RETRY_MS = 1000;
const $ = (id) => document.getElementById(id);
const state = { socket: null, lastSnapshot: 0, lastStamp: null, nextId: 0, pending: {} };
// latency records for the benchmark: [estimate stamp (s), shown (ms, epoch)]
window.cabLatency = [];
window.cabSnapshots = 0;
state.nextId = Math.floor(Math.random() * 1e9) + 1;

function text(id, value, old) {
  const el = $(id);
  el.textContent = value;
  el.classList.toggle('old', Boolean(old));
}

function fmt(value, digits) {
  return (value === null || value === undefined || Number.isNaN(value))
    ? '—' : value.toFixed(digits);
}

function showBanner(kind, message) {
  const banner = $('banner');
  banner.className = 'banner ' + kind;
  banner.textContent = message;
}

function draw(snap) {
  const f = snap.friction;
  const card = $('friction-card');
  card.className = 'card mu band-' + (f && !f.stale ? f.band : 'none');
  text('mu', f ? (f.valid ? fmt(f.mu, 2) : 'invalid') : '—', !f || f.stale);
  const d = snap.decision;
  text('decision', d ? d.text + (d.reason ? ' — ' + d.reason : '') : 'no decision',
       !d || d.stale);
  $('decision').classList.toggle('low', Boolean(d && d.low && !d.stale));
  const c = snap.controller;
  text('mode', c ? c.mode.toUpperCase() : 'controller silent', !c || c.stale);
  let advice = c ? c.reason : '—';
  if (c && c.mode === 'advisory' && c.would_apply) advice = 'WOULD TREAT HERE — ' + c.reason;
  text('advice', advice, !c || c.stale);
  const h = c && c.hint;
  text('hint', h ? (h.active ? 'TREATING FLEET HINT' : 'fleet hint nearby') + ': ' + h.truck
                   + ' found low friction ' + fmt(h.age_s, 0) + ' s ago, ' + fmt(h.distance_m, 0)
                   + ' m from here' : 'no fleet hint', !c || c.stale);
  $('hint').classList.toggle('active', Boolean(h && h.active && !c.stale));
  for (const b of document.querySelectorAll('[data-mode]')) {
    b.classList.toggle('active', Boolean(c && !c.stale && c.mode === b.dataset.mode));
  }
  const blasting = c && !c.stale && c.blast_remaining_s > 0;
  $('btn-blast').classList.toggle('active', Boolean(blasting));
  $('btn-blast').textContent = blasting ? 'BLAST ' + fmt(c.blast_remaining_s, 1) + ' s'
                                        : 'BLAST';
  const a = snap.applicator;
  let appText = a ? (a.unknown ? 'UNKNOWN' : (a.on ? 'SPREADING' : 'off')) : 'relay silent';
  if (a && a.fault) appText += ' — ' + a.fault;
  text('applicator', appText, !a || a.stale);
  $('applicator').classList.toggle('on', Boolean(a && a.on));
  text('spot', snap.spot_m === null ? 'no spot' : 'treating: ' + fmt(snap.spot_m, 0) + ' m',
       !a || a.stale);
  const p = snap.pavement, air = snap.air;
  text('pavement', p ? fmt(p.f, 0) + ' °F' : '—', !p || p.stale);
  text('air', air ? fmt(air.f, 0) + ' °F' : '—', !air || air.stale);
  text('speed', snap.speed_mph === undefined ? '—' : fmt(snap.speed_mph, 0) + ' mph',
       !f || f.stale);
  const m = snap.material;
  text('material', m ? Object.entries(m.totals).map(([k, v]) => k.replace(/_/g, ' ') + ': '
                                                     + fmt(v, 1)).join(', ') || '—' : '—',
       m && m.stale);
  const list = $('faults');
  list.replaceChildren();
  const faults = snap.faults.slice();
  for (const [name, v] of [['friction', f], ['decision', d], ['controller', c],
                           ['relay', a], ['pavement temperature', p]]) {
    if (v && v.stale) faults.unshift({level: 'stale', text: name + ' data stale ('
                                      + fmt(v.age_s, 1) + ' s old)'});
  }
  if (!faults.length) faults.push({level: 'ok', text: 'none'});
  for (const fault of faults) {
    const li = document.createElement('li');
    li.className = fault.level === 'stale' ? 'stale-fault' : fault.level;
    li.textContent = fault.text;
    list.appendChild(li);
  }
  drawTrend(snap.trend);
  const stale = [f, c, a].some((v) => !v || v.stale);
  if (stale) showBanner('stale', 'DATA STALE — do not trust the readings');
  else showBanner('ok', '');
  if (f && f.stamp !== state.lastStamp) {
    state.lastStamp = f.stamp;
    const stamp = f.stamp;
    requestAnimationFrame(() => {
      window.cabLatency.push([stamp, Date.now()]);
      if (window.cabLatency.length > 5000) window.cabLatency.shift();
    });
  }
}

function drawTrend(trend) {
  const canvas = $('trend');
  const ctx = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  const css = getComputedStyle(document.documentElement);
  ctx.clearRect(0, 0, w, h);
  const y = (mu) => h - Math.max(0, Math.min(1, mu)) * h;
  ctx.fillStyle = css.getPropertyValue('--red');
  ctx.globalAlpha = 0.25;
  ctx.fillRect(0, y(0.3), w, h - y(0.3));
  ctx.fillStyle = css.getPropertyValue('--yellow');
  ctx.fillRect(0, y(0.6), w, y(0.3) - y(0.6));
  ctx.globalAlpha = 1.0;
  ctx.strokeStyle = css.getPropertyValue('--fg');
  ctx.lineWidth = 4;
  ctx.beginPath();
  trend.forEach(([dist, mu], i) => {
    const x = w + (dist / 500) * w;
    if (i) ctx.lineTo(x, y(mu)); else ctx.moveTo(x, y(mu));
  });
  ctx.stroke();
}

function send(press) {
  state.pending[press.id] = press;
  if (state.socket && state.socket.readyState === WebSocket.OPEN) {
    state.socket.send(JSON.stringify(press));
  }
}

function pressMode(mode) {
  send({action: 'mode', mode: mode, id: state.nextId++});
  text('reply', 'asking for ' + mode + '…');
}

function pressBlast() {
  // sent once: a blast is never repeated on its own after a lost connection
  const press = {action: 'blast', id: state.nextId++};
  if (!state.socket || state.socket.readyState !== WebSocket.OPEN) {
    text('reply', 'not connected: blast not sent');
    return;
  }
  state.socket.send(JSON.stringify(press));
  text('reply', 'blast asked…');
}

function onReply(reply) {
  if (reply.reply !== null) delete state.pending[reply.reply];
  const el = $('reply');
  el.textContent = (reply.success ? '✔ ' : '✘ ') + reply.message;
  el.classList.toggle('low', !reply.success);
}

function connect() {
  const socket = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://')
                               + location.host + '/ws');
  state.socket = socket;
  socket.onopen = () => {
    // mode presses that got no answer are sent again: the controller answers a repeated
    // id with its first answer, so none is applied twice
    for (const press of Object.values(state.pending)) socket.send(JSON.stringify(press));
  };
  socket.onmessage = (event) => {
    const data = JSON.parse(event.data);
    if ('reply' in data) { onReply(data); return; }
    state.lastSnapshot = performance.now();
    window.cabSnapshots += 1;
    draw(data);
  };
  socket.onclose = () => {
    state.socket = null;
    showBanner('lost', 'CONNECTION LOST — display not updating');
    setTimeout(connect, RETRY_MS);
  };
}

setInterval(() => {
  if (state.socket && performance.now() - state.lastSnapshot > NO_DATA_S * 1000
      && state.lastSnapshot) {
    showBanner('lost', 'CONNECTION LOST — no data for '
               + ((performance.now() - state.lastSnapshot) / 1000).toFixed(0) + ' s');
  }
}, 250);

for (const b of document.querySelectorAll('[data-mode]')) {
  b.addEventListener('click', () => pressMode(b.dataset.mode));
}
$('btn-blast').addEventListener('click', pressBlast);
$('btn-theme').addEventListener('click', () => {
  const root = document.documentElement;
  const day = root.dataset.theme !== 'day';
  root.dataset.theme = day ? 'day' : 'night';
  $('btn-theme').textContent = day ? 'NIGHT' : 'DAY';
});
connect();
