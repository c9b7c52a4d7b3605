// Draws every plotly figure of the page from its JSON data block (scoring.charts.figure_html),
// so that the pages need no inline script under their Content-Security-Policy. A chart is
// drawn when it comes near the viewport (IntersectionObserver), not on load: a BS page holds
// up to a dozen of them, and drawing those below the fold first would keep the page from
// answering. Printing draws them all. Load it with `defer`, after plotly.js (also deferred).
(function () {
  const CONFIG = { displaylogo: false, responsive: true };
  // How far below (or above) the viewport a chart starts drawing: about one screen.
  const MARGIN = "600px 0px";

  function draw(div) {
    if (div.dataset.drawn) return;
    const block = document.querySelector(
      "script[type='application/json'][data-plotly-for='" + CSS.escape(div.id) + "']"
    );
    if (!block) return;
    div.dataset.drawn = "1";
    const figure = JSON.parse(block.textContent);
    Plotly.newPlot(div, figure.data, figure.layout || {}, CONFIG);
  }

  const divs = [];
  for (const block of document.querySelectorAll("script[type='application/json'][data-plotly-for]")) {
    const div = document.getElementById(block.dataset.plotlyFor);
    if (div) divs.push(div);
  }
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
  window.addEventListener("beforeprint", function () {
    divs.forEach(draw);
  });
})();
