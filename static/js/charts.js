// Draws every plotly figure of the page from its JSON data block (scoring.charts.figure_html),
// so that the pages need no inline script under their Content-Security-Policy. A chart is
// drawn when it comes near the viewport (IntersectionObserver), not on load: a BS page holds
// up to a dozen of them. plotly.js itself (its URL in this script's data-plotly) is not in
// the page's way either: it is fetched when the first chart nears the viewport, or once the
// page has loaded and the browser is idle, so that the first chart scrolled to draws at once.
// Printing draws every chart. Load this script with `defer`.
(function () {
  const CONFIG = { displaylogo: false, responsive: true };
  // How far below (or above) the viewport a chart starts drawing: most of a screen.
  const MARGIN = "600px 0px";
  const PLOTLY_SRC = document.currentScript && document.currentScript.dataset.plotly;
  let plotly = null;

  function loadPlotly() {
    if (!plotly) {
      plotly = new Promise(function (resolve, reject) {
        if (window.Plotly || !PLOTLY_SRC) return resolve();
        const tag = document.createElement("script");
        tag.src = PLOTLY_SRC;
        tag.async = true;
        tag.onload = resolve;
        tag.onerror = reject;
        document.head.appendChild(tag);
      });
    }
    return plotly;
  }

  function draw(div) {
    if (div.dataset.drawn) return;
    const block = document.querySelector(
      "script[type='application/json'][data-plotly-for='" + CSS.escape(div.id) + "']"
    );
    if (!block) return;
    div.dataset.drawn = "1";
    loadPlotly().then(function () {
      const figure = JSON.parse(block.textContent);
      return Plotly.newPlot(div, figure.data, figure.layout || {}, CONFIG);
    }).then(function () {
      // A mark per chart drawn, for the browser tests' timings (performance.getEntriesByType).
      performance.mark("chart-drawn:" + div.id);
    });
  }

  const divs = [];
  for (const block of document.querySelectorAll("script[type='application/json'][data-plotly-for]")) {
    const div = document.getElementById(block.dataset.plotlyFor);
    if (div) divs.push(div);
  }
  if (!divs.length) return;
  if (!("IntersectionObserver" in window)) {
    divs.forEach(draw);
    return;
  }
  const observer = new IntersectionObserver(
    function (entries) {
      for (const entry of entries) {
        if (!entry.isIntersecting) continue;
        observer.unobserve(entry.target);
        draw(entry.target);
      }
    },
    { rootMargin: MARGIN }
  );
  divs.forEach(function (div) {
    observer.observe(div);
  });
  window.addEventListener("load", function () {
    (window.requestIdleCallback || window.setTimeout)(loadPlotly);
  });
  window.addEventListener("beforeprint", function () {
    divs.forEach(draw);
  });
})();
