// Draws every plotly figure of the page from its JSON data block (submissions.views.page.
// figure_html), so that the pages need no inline script under their Content-Security-Policy.
// Load it with `defer`, after plotly.js.
(function () {
  const CONFIG = { displaylogo: false, responsive: true };
  for (const block of document.querySelectorAll("script[type='application/json'][data-plotly-for]")) {
    const div = document.getElementById(block.dataset.plotlyFor);
    if (!div) continue;
    const figure = JSON.parse(block.textContent);
    Plotly.newPlot(div, figure.data, figure.layout || {}, CONFIG);
  }
})();
