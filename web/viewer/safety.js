// The safety panel: per body-region phantom a bar of the force on it against
// its ISO/TS 15066 limits, the peak so far and a verdict; the alarm (banner,
// colour, the phantom turning red) while a force is over its limit; the
// contact supervisor's state (armed, in contact mode, disarmed and why), its
// detector and levels; the detection figures of the threshold experiment;
// in compare mode each controller's key figures side by side; in replay the
// verdicts and detection figures of the run's metrics.json.
//
// Stream fields (docs/protocol.md) this reads when they are there, and
// shows "n/a" or "unknown" for when they are not: supervisor {mode, reason,
// since_s, disarmed_total_s; detector, reaction, threshold_N, release_N,
// entries, false_entries where a stream has them}, f_ext_valid,
// alarms {limit_exceeded_s, limit_exceeded_phantom, limit_excursions,
// contact_while_disarmed_s, contacts_while_disarmed; velocity_limit,
// velocity_joint, torque_limit, torque_joint where a stream has them},
// detection {first_true_contact_s, contact_mode_entered_s, detection_delay_s,
// contact_mode_entries, false_entries},
// phantoms[] {name, region, kind, force_N, limit_N, over_limit, peak_force_N,
// peak_time_s, first_over_limit_s, last_over_limit_s, over_limit_excursions,
// quasi_static_limit_N, transient_limit_N, m_R_kg, v_normal_m_per_s,
// v_max_m_per_s}, run_over, speed_limit {time_rate, allowed_m_per_s}; a
// supervisor judging per joint has no Cartesian threshold_N (null) but
// joint_threshold_Nm and joint_release_Nm.
//
// The banner latches: once a phantom went over its limit, or a true contact
// came while the supervisor was disarmed, it says so until the run restarts
// (the stream's figures are kept over every control period, so a spike of
// one period between two frames is not lost).

import { threshold } from './plots.js';

const kRedraw_ms = 100;
// The alarm stays this long after the latest period over a limit: an
// excursion of a few milliseconds may fall between two stream frames.
export const kAlarmHold_s = 2.0;
const kKindText = { quasi_static: 'clamped, quasi-static', transient: 'free, transient' };
// Why the supervisor is disarmed (SupervisorState::disarm_reason): in a
// few words for the badge, and in a sentence for the panel and tooltips.
const kReasonWords = {
  started_in_contact: 'started in contact',
  biased_estimate: 'biased estimate',
  ill_conditioned: 'ill-conditioned estimate',
  switched_off: 'switched off',
  leaving_contact: 'leaving a contact',
};
const kReasonText = {
  started_in_contact: 'the force estimate was over the threshold from the run\'s start',
  biased_estimate: 'the force estimate stays over the release level with no contact to explain it',
  ill_conditioned: 'the Cartesian force estimate is invalid near a singular pose, and no fallback runs',
  switched_off: 'contact mode is switched off (supervisor on: off)',
  leaving_contact: 'it waits for the force to fall below the release level after leaving a contact',
};

function num(v, digits = 1, unit = '') {
  return Number.isFinite(v) ? `${v.toFixed(digits)}${unit}` : 'n/a';
}

function ms(v) {
  return Number.isFinite(v) && v >= 0 ? `${(v * 1000).toFixed(0)} ms` : 'n/a';
}

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

function setText(e, text) {
  if (e.textContent !== text) e.textContent = text;
}

// Style and class writes only when they change (each costs a style pass).
function setStyle(e, prop, value) {
  if (e.style[prop] !== value) e.style[prop] = value;
}

function setClass(e, cls) {
  if (e.className !== cls) e.className = cls;
}

function setFlag(e, cls, on) {
  if (e.classList.contains(cls) !== on) e.classList.toggle(cls, on);
}

export function reasonText(reason) {
  if (!reason) return '';
  return kReasonText[reason] || reason.replace(/_/g, ' ');
}

export function reasonWords(reason) {
  if (!reason) return '';
  return kReasonWords[reason] || reason.replace(/_/g, ' ');
}

function seconds(v, digits = 2) {
  return Number.isFinite(v) ? `${v.toFixed(digits)} s` : 'n/a';
}

// What one world did since its run started, from its frames (the server's
// per-period figures take precedence where the stream has them).
class WorldTrack {
  constructor() {
    this.reset();
  }

  reset() {
    this.t = -Infinity;
    this.phantoms = new Map(); // name -> {peak, peakT, firstOver}
    this.errorSq = 0;
    this.frames = 0;
    this.peakTrue = 0;
    this.firstContact = null;
    this.entered = null;
  }

  add(w, t) {
    if (t < this.t) this.reset();
    this.t = t;
    for (const ph of w.phantoms || []) {
      let p = this.phantoms.get(ph.name);
      if (!p) {
        p = { peak: 0, peakT: null, firstOver: null };
        this.phantoms.set(ph.name, p);
      }
      if (Number.isFinite(ph.peak_force_N)) {
        p.peak = ph.peak_force_N;
        p.peakT = ph.peak_time_s;
      } else if (ph.force_N > p.peak) {
        p.peak = ph.force_N;
        p.peakT = t;
      }
      if (ph.first_over_limit_s !== undefined) p.firstOver = ph.first_over_limit_s;
      else if (ph.over_limit && p.firstOver == null) p.firstOver = t;
    }
    if (Array.isArray(w.joint_error)) {
      let sq = 0;
      for (const e of w.joint_error) sq += e * e;
      this.errorSq += sq;
      this.frames++;
    }
    if (w.f_contact_true_norm > this.peakTrue) this.peakTrue = w.f_contact_true_norm;
  }

  get rmsError() {
    return this.frames ? Math.sqrt(this.errorSq / this.frames) : null;
  }
}

export class SafetyPanel {
  // hosts: {panel, figures (under the force plot), alarm (banner), badge
  // (the header's supervisor badge)}.
  constructor(hosts) {
    this.hosts = hosts;
    this.main = new WorldTrack();
    this.compare = new WorldTrack();
    this.rows = new Map();
    this.rowKey = null;
    this.metrics = null;
    this.frame = null;
    this.lastDraw = 0;
    this.alarmText = '';
    this.build();
  }

  build() {
    const p = this.hosts.panel;
    p.textContent = '';
    const h = el('h2');
    h.append(el('span', '', 'Safety (ISO/TS 15066)'));
    this.note = el('span', 'note', '');
    h.append(this.note);
    p.append(h);
    this.supLine = el('div', 'sup');
    p.append(this.supLine);
    this.rowsHost = el('div');
    p.append(this.rowsHost);
    this.compareHost = el('div');
    p.append(this.compareHost);
    this.metricsHost = el('div', 'figures');
    p.append(this.metricsHost);
  }

  // A new scene (hello): forget the run.
  reset() {
    this.main.reset();
    this.compare.reset();
    this.rowKey = null;
    this.frame = null;
  }

  // Replay: the run's metrics.json (null: none).
  setMetrics(metrics) {
    this.metrics = metrics;
    this.rowKey = null;
    this.metricsKey = null;
    this.draw(true);
  }

  // Marks each phantom of a frame (and its compare world) with `alarm`: over
  // its limit now, or within kAlarmHold_s after the latest period over it.
  annotate(frame) {
    for (const w of [frame, frame.compare]) {
      if (!w) continue;
      for (const ph of w.phantoms || []) {
        const last = ph.last_over_limit_s;
        ph.alarm = !!ph.over_limit ||
          (Number.isFinite(last) && frame.t >= last && frame.t - last < kAlarmHold_s);
      }
    }
  }

  // Every frame of the stream (cheap: the run's figures the frames make).
  track(frame) {
    this.main.add(frame, frame.t);
    if (frame.compare) this.compare.add(frame.compare, frame.t);
  }

  // The frame to show (at most one per animation frame).
  update(frame) {
    this.frame = frame;
    this.alarm(frame);
    this.draw(false);
  }

  // The banner, the view's red frame and the header badge follow every frame.
  // The banner latches for the run: a phantom over its limit (the stream's
  // first_over_limit_s, kept over every period) and a true contact while
  // disarmed stay on it until the run restarts; "now" while it lasts. The
  // view's red frame and the red phantom follow the excursion itself (and
  // kAlarmHold_s after it).
  alarm(frame) {
    const lines = [];
    let now = false;
    const worlds = [['', frame, this.main]];
    if (frame.compare) {
      worlds.push([` (compare world, ${frame.compare.controller || 'other'} controller)`, frame.compare, this.compare]);
    }
    for (const [suffix, w, track] of worlds) {
      for (const ph of w.phantoms || []) {
        const seen = track.phantoms.get(ph.name);
        const first = seen && seen.firstOver != null ? seen.firstOver : null;
        if (!ph.alarm && first == null) continue;
        now = now || !!ph.alarm;
        const kind = ph.kind === 'transient' ? 'transient' : 'quasi-static';
        const limit = `${num(ph.limit_N, 0, ' N')} ${kind} limit`;
        const times = Number.isFinite(ph.over_limit_excursions) && ph.over_limit_excursions > 1
          ? `, ${ph.over_limit_excursions} excursions` : '';
        const peak = Number.isFinite(ph.peak_force_N) ? `peak ${num(ph.peak_force_N, 0, ' N')}` : '';
        if (ph.over_limit) {
          lines.push(`${ph.name}: ${num(ph.force_N, 0, ' N')} now, over its ${limit}${suffix}`);
        } else {
          const when = Number.isFinite(first) ? ` at t = ${first.toFixed(3)} s` : '';
          lines.push(`${ph.name}: ${peak ? `${peak} ` : ''}over its ${limit}${when}${times}${suffix}`);
        }
      }
    }
    const text = [];
    if (lines.length) text.push(`⚠ ISO/TS 15066 LIMIT EXCEEDED — ${lines.join(' · ')}`);
    for (const [suffix, w] of worlds) {
      const a = w.alarms || {};
      if (!Number.isFinite(a.contact_while_disarmed_s)) continue;
      const n = Number.isFinite(a.contacts_while_disarmed) && a.contacts_while_disarmed > 1
        ? ` (${a.contacts_while_disarmed} contacts)` : '';
      text.push(`⚠ A TRUE CONTACT WHILE THE SUPERVISOR WAS DISARMED at t = ${a.contact_while_disarmed_s.toFixed(3)} s${n}` +
        `: it was not detected${suffix}`);
    }
    const sup = frame.supervisor;
    const disarmed = sup && sup.mode === 'disarmed';
    let cls = '';
    if (text.length) {
      cls = now ? 'over' : 'latched';
    } else if (disarmed) {
      text.push(`SUPERVISOR DISARMED — ${reasonWords(sup.reason) || 'no reason given'}: contacts are not detected`);
      cls = 'disarmed';
    }
    const key = `${cls}|${text.join('\n')}`;
    const a = this.hosts.alarm;
    if (key !== this.alarmText) {
      this.alarmText = key;
      a.replaceChildren(...text.map((t) => el('div', 'alarm-line', t)));
      if (cls === 'over' || cls === 'latched') {
        a.lastChild.append(el('span', 'alarm-note', ' until the run restarts (⟲ run again)'));
      }
      a.classList.toggle('hidden', !text.length);
      a.dataset.kind = cls;
      a.title = disarmed && cls === 'disarmed' ? `the supervisor is disarmed because ${reasonText(sup.reason)}` : '';
    }
    document.body.classList.toggle('alarm', now);
    this.badge(frame);
  }

  // The header's supervisor badge: ARMED (green), CONTACT (amber), DISARMED
  // with why (red), from the stream's supervisor.mode; class on/off says
  // whether contact mode holds (scripts and tests read it), data-mode the mode.
  badge(frame) {
    const b = this.hosts.badge;
    const sup = frame.supervisor;
    const on = !!frame.contact_mode;
    let mode;
    let text;
    let title;
    if (sup && sup.mode) {
      mode = sup.mode;
      const since = Number.isFinite(sup.since_s) ? ` since t = ${sup.since_s.toFixed(3)} s` : '';
      const total = Number.isFinite(sup.disarmed_total_s) ? `; disarmed ${sup.disarmed_total_s.toFixed(2)} s of the run in all` : '';
      if (mode === 'contact') {
        text = 'CONTACT';
        title = `contact mode: the supervisor reacts to a detected contact${since}${total}`;
      } else if (mode === 'disarmed') {
        text = `DISARMED — ${reasonWords(sup.reason) || 'no reason given'}`;
        title = `disarmed${since}: it would not react to a contact now, because ${reasonText(sup.reason) || 'of no reason given'}${total}`;
      } else {
        text = 'ARMED';
        title = `armed${since}: the supervisor watches the force estimate${total}`;
      }
    } else {
      // A stream (or a replayed file) without the supervisor's mode: whether
      // it is armed is not known, and the badge must not suggest it is.
      mode = on ? 'contact' : 'unknown';
      text = on ? 'CONTACT' : 'free motion · armed: unknown';
      title = on ? 'contact mode (the data has no supervisor mode)' : 'the data says no more than: not in contact mode';
    }
    const cls = `badge ${mode} ${on ? 'on' : 'off'}`;
    if (b.className !== cls) b.className = cls;
    if (b.dataset.state !== (on ? 'on' : 'off')) b.dataset.state = on ? 'on' : 'off';
    if (b.dataset.mode !== mode) b.dataset.mode = mode;
    if (b.title !== title) b.title = title;
    setText(b, text);
  }

  // Redraws at most every kRedraw_ms; a frame that comes sooner is drawn
  // then (a paused run's last frame must show too).
  draw(force) {
    const now = performance.now();
    if (!force && now - this.lastDraw < kRedraw_ms) {
      if (!this.trailing) this.trailing = setTimeout(() => this.draw(true), kRedraw_ms - (now - this.lastDraw));
      return;
    }
    clearTimeout(this.trailing);
    this.trailing = null;
    this.lastDraw = now;
    const f = this.frame;
    this.drawSupervisor(f);
    this.drawRows(f);
    this.drawCompare(f);
    this.drawDetection(f);
    this.drawMetrics();
  }

  drawSupervisor(f) {
    const line = this.supLine;
    const sup = f && f.supervisor;
    const lv = f ? threshold(f) : null;
    const key = f ? JSON.stringify([sup, lv, f.contact_mode, f.f_ext_valid, f.alarms, f.speed_limit]) : '';
    if (key === this.supKey) return;
    this.supKey = key;
    line.textContent = '';
    if (!f) return;
    line.append(el('span', '', 'supervisor'));
    if (sup && sup.mode) {
      const s = el('span', `state ${sup.mode}`, sup.mode === 'contact' ? 'CONTACT MODE' : sup.mode.toUpperCase());
      s.dataset.mode = sup.mode;
      line.append(s);
      if (sup.mode === 'disarmed') line.append(el('span', 'warn', `because ${reasonText(sup.reason) || 'of no reason given'}`));
      if (Number.isFinite(sup.since_s)) line.append(el('span', 'numbers', `since ${seconds(sup.since_s, 3)}`));
      // The time disarmed, once there is any (the badge's tooltip has it always).
      if (sup.disarmed_total_s > 0) {
        const d = el('span', 'numbers bad', `disarmed ${seconds(sup.disarmed_total_s)} of the run`);
        d.dataset.figure = 'disarmed-total';
        line.append(d);
      }
    } else {
      line.append(el('span', `state ${f.contact_mode ? 'contact' : 'unknown'}`, f.contact_mode ? 'CONTACT MODE' : 'free motion'));
      line.append(el('span', 'warn', 'armed or disarmed: unknown (not in the data)'));
    }
    line.append(el('span', 'numbers', `detector ${sup && sup.detector ? sup.detector : 'n/a'}`));
    if (sup && sup.joint_space && Array.isArray(sup.joint_threshold_Nm)) {
      const levels = (xs) => xs.map((x) => num(x, 1)).join(', ');
      line.append(el('span', 'numbers', `per joint: in [${levels(sup.joint_threshold_Nm)}] / out [${levels(sup.joint_release_Nm || [])}] Nm`));
    } else {
      line.append(el('span', 'numbers', `in ${num(lv.enter, 1, ' N')} / out ${num(lv.release, 1, ' N')}`));
    }
    if (sup && sup.reaction) line.append(el('span', 'numbers', `reaction ${sup.reaction}`));
    if (f.f_ext_valid === false) line.append(el('span', 'warn', 'F̂ext invalid (near a singular pose)'));
    else if (typeof f.f_ext_valid !== 'boolean') line.append(el('span', 'numbers', 'F̂ext validity unknown'));
    const alarms = f.alarms || {};
    if (Number.isFinite(alarms.contact_while_disarmed_s)) {
      const n = Number.isFinite(alarms.contacts_while_disarmed) ? alarms.contacts_while_disarmed : 1;
      line.append(el('span', 'warn', `${n} true contact${n === 1 ? '' : 's'} while disarmed, the first at ${alarms.contact_while_disarmed_s.toFixed(3)} s`));
    }

    if (Number.isFinite(alarms.velocity_limit)) {
      line.append(el('span', 'warn', `joint ${alarms.velocity_joint ?? '?'} over its velocity limit at ${alarms.velocity_limit.toFixed(2)} s`));
    }
    if (Number.isFinite(alarms.torque_limit)) {
      line.append(el('span', 'warn', `joint ${alarms.torque_joint ?? '?'} at its torque limit at ${alarms.torque_limit.toFixed(2)} s`));
    }
    const speed = f.speed_limit;
    if (speed && Number.isFinite(speed.allowed_m_per_s)) {
      line.append(el('span', 'numbers', `speed limit ${speed.allowed_m_per_s.toFixed(2)} m/s` +
        (Number.isFinite(speed.time_rate) ? `, timing × ${speed.time_rate.toFixed(2)}` : '')));
    }
  }

  // One row per phantom, rebuilt when the set of phantoms changes.
  drawRows(f) {
    const live = f ? f.phantoms || [] : [];
    const recorded = this.metrics && Array.isArray(this.metrics.safety) ? this.metrics.safety : [];
    const names = live.length ? live.map((p) => p.name) : recorded.map((p) => p.name);
    const key = names.join();
    if (key !== this.rowKey) {
      this.rowKey = key;
      this.rowsHost.textContent = '';
      this.rows.clear();
      if (!names.length) this.rowsHost.append(el('div', 'numbers', 'no body-region phantom in this scenario'));
      for (const name of names) {
        const row = el('div', 'phantom-row');
        row.dataset.phantom = name;
        const line = el('div', 'line');
        const nameEl = el('span', 'name', name);
        const kind = el('span', 'kind');
        const verdict = el('span', 'verdict none', '–');
        line.append(nameEl, kind, verdict);
        const bar = el('div', 'bar');
        const fill = el('div', 'fill');
        const peak = el('div', 'peak');
        const qs = el('div', 'limit');
        const tr = el('div', 'limit transient');
        const qsTick = el('div', 'tick');
        const trTick = el('div', 'tick');
        bar.append(fill, qs, tr, qsTick, trTick, peak);
        const numbers = el('div', 'numbers');
        const pfl = el('div', 'numbers');
        row.append(line, bar, numbers, pfl);
        this.rowsHost.append(row);
        this.rows.set(name, { row, kind, verdict, bar, fill, peak, qs, tr, qsTick, trTick, numbers, pfl });
      }
    }
    for (const name of names) {
      const r = this.rows.get(name);
      const ph = live.find((p) => p.name === name) || null;
      const rec = recorded.find((p) => p.name === name) || null;
      this.drawRow(r, ph, rec, this.main.phantoms.get(name), f);
    }
  }

  drawRow(r, ph, rec, track, f) {
    const region = (ph && ph.region) || (rec && rec.body_region) || '';
    const kind = (ph && ph.kind) || (rec && rec.kind) || '';
    setText(r.kind, `${region.replace(/_/g, ' ')} · ${kKindText[kind] || kind}`);
    // The limits: the kind's own from the stream; both from metrics.json or
    // the stream when it carries them.
    const limit = ph ? ph.limit_N : rec ? rec.limit_N : null;
    const qsLimit = (ph && ph.quasi_static_limit_N) ?? (rec && rec.quasi_static_limit_N) ??
      (kind === 'quasi_static' ? limit : null);
    const trLimit = (ph && ph.transient_limit_N) ?? (rec && rec.transient_limit_N) ??
      (kind === 'transient' ? limit : null);
    const force = ph ? ph.force_N : null;
    // A replay with its metrics.json: the run's own figures and verdict.
    const recorded = rec && (!ph || (f && f.replayed));
    const peak = recorded ? rec.peak_force_N : track && ph ? track.peak : null;
    const peakT = recorded ? rec.peak_time_s : track && ph ? track.peakT : null;
    const scale = 1.15 * Math.max(limit || 0, qsLimit || 0, trLimit || 0, peak || 0, 1);
    const pct = (v) => `${Math.max(0, Math.min(100, (100 * v) / scale)).toFixed(2)}%`;
    const over = !!(ph && (ph.alarm ?? ph.over_limit));
    setFlag(r.row, 'over', over);
    setStyle(r.fill, 'width', pct(force || 0));
    setClass(r.fill, `fill${force > (limit || Infinity) ? ' over' : force > 0.5 * (limit || Infinity) ? ' near' : ''}`);
    setStyle(r.peak, 'left', pct(peak || 0));
    setFlag(r.peak, 'hidden', !(peak > 0));
    const place = (line, tick, v, label) => {
      setFlag(line, 'hidden', !Number.isFinite(v));
      setFlag(tick, 'hidden', !Number.isFinite(v));
      if (!Number.isFinite(v)) return;
      setStyle(line, 'left', pct(v));
      setStyle(tick, 'left', pct(v));
      // Labels of limits in the right half go to the left of their line.
      setFlag(tick, 'left', v / scale > 0.5);
      setText(tick, `${v.toFixed(0)} N ${label}`);
    };
    const sameLimits = Number.isFinite(qsLimit) && qsLimit === trLimit;
    place(r.qs, r.qsTick, qsLimit, sameLimits ? 'limit' : 'QS');
    place(r.tr, r.trTick, sameLimits ? null : trLimit, 'transient');
    const barTitle = sameLimits ? `limit ${num(qsLimit, 0, ' N')} (this region has no 2× transient allowance)`
      : `quasi-static (QS) limit ${num(qsLimit, 0, ' N')}, transient limit ${num(trLimit, 0, ' N')}; black: the peak`;
    if (r.bar.title !== barTitle) r.bar.title = barTitle;

    // The verdict. Live: FAIL from the first period over the limit on (it
    // stays), PASS so far otherwise. Replay with metrics.json: the run's.
    let verdict;
    let cls;
    let why = '';
    if (recorded) {
      verdict = rec.pass ? 'PASS' : 'FAIL';
      cls = rec.pass ? 'pass' : 'fail';
      why = rec.verdict || '';
    } else if (track && track.firstOver != null) {
      verdict = ph && ph.over_limit ? 'OVER LIMIT' : 'FAIL';
      cls = 'fail';
      why = `over the ${num(limit, 0, ' N')} ${kind === 'quasi_static' ? 'quasi-static ' : ''}limit at t = ${num(track.firstOver, 2, ' s')}`;
      if (kind === 'quasi_static') {
        r.verdict.dataset.note = 'The live check holds every control period to the limit of the phantom\'s kind; ' +
          'the run\'s verdict (seabed run, metrics.json) lets the first 0.5 s of a clamping reach the transient limit.';
      }
    } else if (ph) {
      verdict = f && f.run_over ? 'PASS (force)' : 'PASS so far';
      cls = 'pass';
      why = `every period within the ${num(limit, 0, ' N')} limit`;
    } else {
      verdict = '–';
      cls = 'none';
    }
    setText(r.verdict, verdict);
    setClass(r.verdict, `verdict ${cls}`);
    const title = r.verdict.dataset.note && cls === 'fail' && !rec ? `${why}. ${r.verdict.dataset.note}` : why;
    if (r.verdict.title !== title) r.verdict.title = title;
    const parts = [];
    if (ph && Number.isFinite(force)) parts.push(`now ${num(force, 1, ' N')}`);
    parts.push(`peak ${num(peak, 1, ' N')}${Number.isFinite(peakT) && peakT >= 0 ? ` at ${peakT.toFixed(2)} s` : ''}`);
    if (rec && Number.isFinite(rec.quasi_static_force_N) && rec.kind === 'quasi_static') {
      parts.push(`held ${num(rec.quasi_static_force_N, 1, ' N')}`);
    }
    parts.push(`limit ${num(limit, 0, ' N')}`);
    if (why && cls === 'fail') parts.push(why);
    setText(r.numbers, parts.join(' · '));
    const pfl = [];
    const src = ph || rec || {};
    if (Number.isFinite(src.m_R_kg)) pfl.push(`arm's effective mass m_R ${src.m_R_kg.toFixed(2)} kg`);
    if (Number.isFinite(src.v_normal_m_per_s)) pfl.push(`speed towards it ${src.v_normal_m_per_s.toFixed(2)} m/s`);
    if (Number.isFinite(src.v_max_m_per_s)) pfl.push(`permissible ${src.v_max_m_per_s.toFixed(2)} m/s`);
    setText(r.pfl, pfl.join(' · '));
    setFlag(r.pfl, 'hidden', !pfl.length);
    const fast = Number.isFinite(src.v_normal_m_per_s) && Number.isFinite(src.v_max_m_per_s) &&
      src.v_normal_m_per_s > src.v_max_m_per_s;
    setFlag(r.pfl, 'bad', fast);
  }

  // The threshold experiment's figures, under the force plot.
  drawDetection(f) {
    const host = this.hosts.figures;
    const parts = [];
    const d = (f && f.detection) || (!f || f.replayed ? this.metrics && this.metrics.detection : null) || null;
    const sup = f && f.supervisor;
    const entries = sup && Number.isFinite(sup.entries) ? sup.entries
      : d && Number.isFinite(d.contact_mode_entries) ? d.contact_mode_entries : null;
    const falseEntries = sup && Number.isFinite(sup.false_entries) ? sup.false_entries
      : d && Number.isFinite(d.false_entries) ? d.false_entries
        : d && Number.isFinite(d.false_triggers) ? d.false_triggers : null;
    const first = d && Number.isFinite(d.first_true_contact_s) && d.first_true_contact_s >= 0 ? d.first_true_contact_s : null;
    const entered = d && Number.isFinite(d.contact_mode_entered_s) && d.contact_mode_entered_s >= 0 ? d.contact_mode_entered_s : null;
    let delay = 'n/a';
    if (d) {
      if (first == null) delay = 'no contact yet';
      else if (entered == null) delay = `not detected (contact at ${first.toFixed(3)} s)`;
      else delay = ms(d.detection_delay_s);
    }
    parts.push(['detection delay', delay, 'detection-delay']);
    parts.push(['entries', entries == null ? 'n/a' : String(entries), 'entries']);
    parts.push(['false entries', falseEntries == null ? 'n/a' : String(falseEntries), 'false-entries', falseEntries > 0]);
    if (first != null) parts.push(['first true contact', `${first.toFixed(3)} s`, 'first-contact']);
    if (d && Number.isFinite(d.peak_force_before_detection_N) && this.metrics && f && f.replayed) {
      parts.push(['peak before detection', `${d.peak_force_before_detection_N.toFixed(1)} N`, 'peak-before']);
    }
    const key = JSON.stringify(parts);
    if (key === this.detectionKey) return;
    this.detectionKey = key;
    host.textContent = '';
    for (const [label, value, id, bad] of parts) {
      const s = el('span');
      s.dataset.figure = id;
      s.append(`${label} `);
      s.append(el('b', bad ? 'bad' : '', value));
      host.append(s);
    }
  }

  // Compare mode: the key figures of both worlds side by side.
  drawCompare(f) {
    const host = this.compareHost;
    if (!f || !f.compare) {
      if (host.childNodes.length) host.textContent = '';
      return;
    }
    const worlds = [[f.controller || 'this', f, this.main], [f.compare.controller || 'other', f.compare, this.compare]];
    const rows = [];
    const peakOf = (w, track) => {
      const phs = w.phantoms || [];
      if (phs.length) return Math.max(...phs.map((p) => (track.phantoms.get(p.name) || { peak: 0 }).peak));
      return track.peakTrue;
    };
    const anyPhantom = (f.phantoms || []).length > 0;
    rows.push([anyPhantom ? 'peak phantom force' : 'peak contact force', ...worlds.map(([, w, t]) => num(peakOf(w, t), 1, ' N'))]);
    rows.push(['detection delay', ...worlds.map(([, w]) => (w.detection ? ms(w.detection.detection_delay_s) : 'n/a'))]);
    const falseOf = (w) => {
      const v = w.supervisor && Number.isFinite(w.supervisor.false_entries) ? w.supervisor.false_entries
        : w.detection && Number.isFinite(w.detection.false_entries) ? w.detection.false_entries : null;
      return v == null ? 'n/a' : String(v);
    };
    rows.push(['false entries', ...worlds.map(([, w]) => falseOf(w))]);
    rows.push(['RMS joint error ‖e‖', ...worlds.map(([, , t]) => (t.rmsError == null ? 'n/a' : `${(t.rmsError * 1000).toFixed(2)} mrad`))]);
    const key = JSON.stringify([worlds.map(([n]) => n), rows]);
    if (key === this.compareKey && host.childNodes.length) return;
    this.compareKey = key;
    host.textContent = '';
    const table = el('table', 'compare');
    table.id = 'compare-figures';
    const head = el('tr');
    head.append(el('th', '', 'compare'), ...worlds.map(([n], i) => el('th', '', `${n}${i ? ' (translucent, dashed)' : ''}`)));
    table.append(head);
    for (const r of rows) {
      const tr = el('tr');
      r.forEach((c) => tr.append(el('td', '', c)));
      table.append(tr);
    }
    host.append(table);
  }

  // Replay: the run's overall verdict from metrics.json.
  drawMetrics() {
    const host = this.metricsHost;
    const m = this.metrics;
    if (!m) {
      if (host.childNodes.length) host.textContent = '';
      setText(this.note, this.frame && this.frame.replayed ? 'replay: open its metrics.json for the verdicts' : 'live');
      this.note.title = this.frame && this.frame.replayed ? ''
        : 'live: FAIL from the first control period over the limit of its kind (the stream checks every period); ' +
          'the full verdict of a run (quasi-static median, pressure) is seabed run\'s metrics.json';
      return;
    }
    setText(this.note, 'recorded run (metrics.json)');
    const key = JSON.stringify([m.verdict, m.failed_expectations]);
    if (key === this.metricsKey) return;
    this.metricsKey = key;
    host.textContent = '';
    const v = el('span');
    v.dataset.figure = 'run-verdict';
    v.append('run verdict ');
    v.append(el('b', m.verdict === 'pass' ? '' : 'bad', String(m.verdict || 'n/a').toUpperCase()));
    host.append(v);
    const failed = Array.isArray(m.failed_expectations) ? m.failed_expectations : [];
    if (failed.length) host.append(el('span', 'bad', `failed: ${failed.join('; ')}`));
  }
}
