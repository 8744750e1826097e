// The plots of a seabed sweep summary (sweep.html, written by app/sweep.cc):
// each metric against the first swept parameter, one point per run. uPlot is
// inlined before this script; nothing is loaded from the network.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('seabed-sweep').textContent);
  const cols = data.columns;
  const box = document.getElementById('sweep-plots');
  if (data.rows.length === 0) { box.textContent = 'No runs yet.'; return; }
  // x: the first parameter (numbers, or the index of each distinct text), else the run index.
  const xc = data.parameters > 0 ? 1 : 0;
  const raw = data.rows.map(r => r[xc]);
  const numeric = raw.every(v => v !== '' && isFinite(Number(v)));
  const categories = numeric ? [] : Array.from(new Set(raw));
  const xOf = v => numeric ? Number(v) : categories.indexOf(v);
  const order = data.rows.map((r, i) => i).sort((a, b) => xOf(raw[a]) - xOf(raw[b]));
  const x = order.map(i => xOf(raw[i]));
  const metrics = cols.map((name, c) => ({ name, c }))
    .filter(m => m.c > data.parameters && !['verdict', 'iso_verdict', 'failed_expectations', 'wall_time_s'].includes(m.name));
  const verdictCol = cols.indexOf('verdict');
  const sync = uPlot.sync('seabed-sweep');
  const plots = [];
  for (const m of metrics) {
    const y = order.map(i => { const v = data.rows[i][m.c]; return v === '' || !isFinite(Number(v)) ? null : Number(v); });
    const failed = order.map((i, k) => data.rows[i][verdictCol] === 'pass' ? null : y[k]);
    const el = document.createElement('div');
    el.className = 'plot';
    box.appendChild(el);
    const opts = {
      title: m.name,
      width: Math.max(320, Math.floor((box.clientWidth || 900) / 2) - 12),
      height: 220,
      cursor: { sync: { key: sync.key } },
      scales: { x: { time: false } },
      axes: [{ label: cols[xc], values: numeric ? undefined : (u, ticks) => ticks.map(t => categories[t] ?? '') },
             { size: 60 }],
      series: [{ label: cols[xc], value: (u, v) => v == null ? '' : (numeric ? v : categories[v]) },
               { label: 'run', stroke: '#1f77b4', width: 0, points: { show: true, size: 7, fill: '#1f77b4' },
                 paths: () => null },
               { label: 'not passing', stroke: '#b3141b', width: 0, points: { show: true, size: 9, fill: '#b3141b' },
                 paths: () => null }],
    };
    el.style.display = 'inline-block';
    plots.push(new uPlot(opts, [x, y, failed], el));
  }
})();
