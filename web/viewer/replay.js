// Replay of a recorded run: the timeseries.csv of `seabed run` (columns of
// app/recorder.cc's timeseries_csv_header: t_s, q1_rad..., q_d1_rad...,
// theta_j1_rad..., tau_m1_Nm..., tau_c1_Nm..., tau_el_hat1_Nm...,
// tau_el_true1_Nm..., tau_ext_hat1_Nm..., f_ext_hat_x_N..., f_contact_x_N...,
// tool_x_m..., tool_d_x_m..., contact_mode, in_contact), turned into frames
// of the same shape as the live `state` messages, so the 3D view and the
// plots draw both with the same code.

function jointColumns(index, stem, unit) {
  const cols = [];
  for (let i = 1; index.has(`${stem}${i}_${unit}`); ++i) cols.push(index.get(`${stem}${i}_${unit}`));
  return cols;
}

function axisColumns(index, stem, unit) {
  const cols = ['x', 'y', 'z'].map((a) => index.get(`${stem}${a}_${unit}`));
  return cols.every((c) => c !== undefined) ? cols : null;
}

// Parses the CSV text; throws with the reason when it is not a timeseries.csv.
// The contact levels come from the file's threshold_N and release_N columns
// when it has them, else from `levels` ({threshold_N, release_N}, or null).
export function parseTimeseries(text, name = 'timeseries.csv', levels = null) {
  const lines = text.split(/\r?\n/).filter((l) => l.length);
  if (lines.length < 2) throw new Error(`${name}: no data rows`);
  const header = lines[0].split(',');
  const index = new Map(header.map((h, i) => [h.trim(), i]));
  if (!index.has('t_s')) throw new Error(`${name}: no t_s column; not a seabed timeseries.csv`);
  const q = jointColumns(index, 'q', 'rad');
  if (!q.length) throw new Error(`${name}: no q1_rad column; not a seabed timeseries.csv`);
  const qd = jointColumns(index, 'q_d', 'rad');
  const theta = jointColumns(index, 'theta_j', 'rad');
  const tauM = jointColumns(index, 'tau_m', 'Nm');
  const tauElHat = jointColumns(index, 'tau_el_hat', 'Nm');
  const tauExtHat = jointColumns(index, 'tau_ext_hat', 'Nm');
  const fExt = axisColumns(index, 'f_ext_hat_', 'N');
  const fContact = axisColumns(index, 'f_contact_', 'N');
  const tool = axisColumns(index, 'tool_', 'm');
  const toolD = axisColumns(index, 'tool_d_', 'm');
  const cMode = index.get('contact_mode');
  const inContact = index.get('in_contact');
  // The supervisor's mode and disarm reason are words (timeseries.csv of
  // seabed run); f_ext_valid is 1 or 0.
  const supMode = index.get('supervisor_mode');
  const supReason = index.get('disarm_reason');
  const fValid = index.get('f_ext_valid');
  // Each phantom's force and each object's pose, where the file has them
  // (phantom_NAME_force_N, object_NAME_x_m ... _qw).
  const phantomCols = header.map((h) => /^phantom_(.+)_force_N$/.exec(h.trim())).filter(Boolean)
    .map((m) => ({ name: m[1], col: index.get(m[0]) }));
  const objectCols = header.map((h) => /^object_(.+)_x_m$/.exec(h.trim())).filter(Boolean).map((m) => {
    const at = (k) => index.get(`object_${m[1]}_${k}`);
    const p = ['x_m', 'y_m', 'z_m'].map(at);
    const q = ['qx', 'qy', 'qz', 'qw'].map(at);
    return { name: m[1], p, q: q.every((c) => c !== undefined) ? q : null };
  }).filter((o) => o.p.every((c) => c !== undefined));
  const thresholdCol = index.get('threshold_N');
  const releaseCol = index.get('release_N');
  const level = (col, key) => (col !== undefined ? (v) => v[col] : () => (levels ? levels[key] : null));
  const thresholdOf = level(thresholdCol, 'threshold_N');
  const releaseOf = level(releaseCol, 'release_N');

  const frames = [];
  for (let r = 1; r < lines.length; ++r) {
    const cells = lines[r].split(',');
    const v = cells.map(Number);
    if (v.length < header.length) throw new Error(`${name}: row ${r + 1} has ${v.length} of ${header.length} columns`);
    const pick = (cols) => (cols ? cols.map((c) => v[c]) : null);
    const qr = pick(q);
    const qdr = qd.length ? pick(qd) : null;
    const f = pick(fExt);
    const fc = pick(fContact);
    frames.push({
      t: v[index.get('t_s')],
      q: qr,
      q_d: qdr,
      theta: theta.length ? pick(theta) : null,
      joint_error: qdr ? qdr.map((x, i) => x - qr[i]) : null,
      tau_m: tauM.length ? pick(tauM) : null,
      tau_el_hat: tauElHat.length ? pick(tauElHat) : null,
      tau_ext_hat: tauExtHat.length ? pick(tauExtHat) : null,
      f_ext_hat: f,
      f_ext_hat_norm: f ? Math.hypot(...f) : null,
      f_contact_true: fc,
      f_contact_true_norm: fc ? Math.hypot(...fc) : null,
      ee: { p: pick(tool), p_d: pick(toolD) },
      contact_mode: cMode !== undefined ? v[cMode] === 1 : false,
      in_contact: inContact !== undefined ? v[inContact] === 1 : false,
      supervisor: supMode !== undefined ? { mode: cells[supMode].trim(), reason: supReason !== undefined ? cells[supReason].trim() : '' } : undefined,
      f_ext_valid: fValid !== undefined ? v[fValid] === 1 : undefined,
      threshold_N: thresholdOf(v),
      release_N: releaseOf(v),
      phantoms: phantomCols.length ? phantomCols.map((ph) => ({ name: ph.name, force_N: v[ph.col] })) : undefined,
      objects: objectCols.length ? objectCols.map((o) => ({ name: o.name, p: o.p.map((c) => v[c]), q: o.q ? o.q.map((c) => v[c]) : null })) : undefined,
      replayed: true,
    });
  }
  return { frames, dof: q.length };
}

// The replay bar: a slider over the frames, play/pause at recorded speed.
export class ReplayBar {
  // onFrame(frames, k): draw frame k; onExit(): back to live.
  constructor(elements, onFrame, onExit) {
    this.el = elements;
    this.onFrame = onFrame;
    this.frames = [];
    this.k = 0;
    this.playing = false;
    this.el.slider.addEventListener('input', () => {
      this.stop();
      this.show(Number(this.el.slider.value));
    });
    this.el.play.addEventListener('click', () => (this.playing ? this.stop() : this.play()));
    this.el.exit.addEventListener('click', () => {
      this.stop();
      this.frames = [];
      this.el.slider.disabled = true;
      this.el.play.disabled = true;
      this.el.exit.classList.add('hidden');
      this.el.time.textContent = 'replay: none';
      onExit();
    });
  }

  get active() {
    return this.frames.length > 0;
  }

  load(frames, label, canExit) {
    this.stop();
    this.frames = frames;
    this.label = label;
    this.el.slider.max = String(frames.length - 1);
    this.el.slider.disabled = false;
    this.el.play.disabled = false;
    this.el.exit.classList.toggle('hidden', !canExit);
    this.show(0);
  }

  show(k) {
    this.k = Math.max(0, Math.min(this.frames.length - 1, k));
    this.el.slider.value = String(this.k);
    const f = this.frames[this.k];
    const end = this.frames[this.frames.length - 1].t;
    this.el.time.textContent = `replay ${this.label}: t = ${f.t.toFixed(3)} s of ${end.toFixed(3)} s`;
    this.onFrame(this.frames, this.k);
  }

  play() {
    if (this.k >= this.frames.length - 1) this.show(0);
    this.playing = true;
    this.el.play.textContent = 'pause';
    const t0 = performance.now() / 1000 - this.frames[this.k].t;
    const tick = () => {
      if (!this.playing) return;
      const t = performance.now() / 1000 - t0;
      let k = this.k;
      while (k < this.frames.length - 1 && this.frames[k + 1].t <= t) k++;
      this.show(k);
      if (k >= this.frames.length - 1) this.stop();
      else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  stop() {
    this.playing = false;
    this.el.play.textContent = 'play';
  }
}
