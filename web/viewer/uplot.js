// uPlot as a module: index.html loads its minified script (51 kB against the
// 145 kB of the unminified ES module), which defines the global uPlot.
const uPlot = window.uPlot;
if (!uPlot) throw new Error('uPlot did not load (/vendor/uplot/dist/uPlot.iife.min.js)');
export default uPlot;
