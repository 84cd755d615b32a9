/* Loaded on pages with ipywidgets, between require.js and the widget manager
 * (book/_config.yml: nb_ipywidgets_js keeps that order).  Two fixes for the
 * offline @jupyter-widgets/html-manager 1.x in _static/html-manager/:
 *
 * 1. Its AMD modules derive the URL of their font files from their module
 *    id ("@jupyter-widgets/html-manager/dist/..."), relative to the page, which
 *    404s.  Map that id to the local copy.
 * 2. It typesets widget labels with the MathJax 2 API (MathJax.Hub.Queue),
 *    which MathJax 3 lacks ("Cannot read properties of undefined (reading
 *    'Queue')").  Provide a small bridge to MathJax 3's typesetPromise.
 */
(function () {
  "use strict";
  var here = document.currentScript && document.currentScript.src;
  var base = new URL("html-manager/", here || document.baseURI).href;
  window.__jupyter_widgets_assets_path__ = base;
  if (window.requirejs) {
    window.requirejs.config({ paths: { "@jupyter-widgets/html-manager/dist": base.replace(/\/$/, "") } });
  }

  function installHubBridge() {
    var MJ = window.MathJax;
    if (!MJ || MJ.Hub || typeof MJ.typesetPromise !== "function") return;
    MJ.Hub = {
      Queue: function () {
        for (var i = 0; i < arguments.length; i++) {
          var job = arguments[i];
          if (Array.isArray(job) && job[0] === "Typeset") {
            var el = job[2];
            MJ.startup.promise = MJ.startup.promise
              .then(function () { return MJ.typesetPromise(el ? [el] : undefined); })
              .catch(function (err) { console.warn("MathJax typeset of a widget failed:", err); });
          } else if (typeof job === "function") {
            job();
          }
        }
      },
    };
  }
  // MathJax 3 is loaded with `defer`: it is ready by DOMContentLoaded, and the
  // widget manager renders on `load`, after that.
  document.addEventListener("DOMContentLoaded", installHubBridge);
})();
