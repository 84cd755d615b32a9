/* Accessible names for controls the book does not write itself (book/_ext/ehdob_web.py;
 * found by tests/test_a11y.py with axe-core). An accessible name must contain the visible
 * text (WCAG 2.5.3, axe "label-content-name-mismatch") and every slider needs one
 * (axe "aria-input-field-name").
 *  - the theme's search button: its aria-label "Search" hid "Ctrl + K": name from content;
 *  - the theme's colour-mode button: "Color mode" is its name; the titles ("Light", "Dark",
 *    "System Settings") inside its icons (Font Awesome SVGs) are removed, as the icons are
 *    decorative;
 *  - sliders of embedded ipywidgets (noUiSlider handles): named after the widget's label.
 */
(function () {
  "use strict";
  function fix() {
    document.querySelectorAll(".search-button-field[aria-label]").forEach(function (b) {
      b.removeAttribute("aria-label");
    });
    document.querySelectorAll(".theme-switch-button i, .search-button-field i").forEach(function (i) {
      i.setAttribute("aria-hidden", "true");
      i.removeAttribute("title");
    });
    document.querySelectorAll(".theme-switch-button svg, .search-button-field svg").forEach(function (svg) {
      svg.removeAttribute("aria-labelledby");
      svg.querySelectorAll("title").forEach(function (t) { t.remove(); });
    });
    document.querySelectorAll('[role="slider"]:not([aria-label]):not([aria-labelledby])').forEach(function (h) {
      var widget = h.closest(".widget-slider, .widget-hslider, .widget-vslider, .jupyter-widgets");
      var label = widget && widget.querySelector(".widget-label");
      var text = label && label.textContent.trim();
      if (text) h.setAttribute("aria-label", text);
    });
  }
  var pending = false;
  function later() {          // widgets render after load: re-check, at most once per frame
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(function () { pending = false; fix(); });
  }
  function start() {
    fix();
    new MutationObserver(later).observe(document.body, { childList: true, subtree: true });
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
