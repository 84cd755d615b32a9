/* Self-check exercises of the ehdob book (book/_ext/ehdob_selfcheck.py).
 *
 * No kernel, no network, works from file://.  parseAnswer and judge mirror
 * ehdob_core/selfcheck.py (parse_answer, judge) line by line; keep them
 * trivial and identical (tests/test_selfcheck.py runs both on the same inputs).
 */
(function () {
  "use strict";

  // ehdob_core.selfcheck.ANSWER_PATTERN, verbatim
  var ANSWER_PATTERN = "[+-]?(?:[0-9]+(?:\\.[0-9]*)?|\\.[0-9]+)(?:[eE][+-]?[0-9]+)?";
  var ANSWER = new RegExp("^(?:" + ANSWER_PATTERN + ")$");
  // ehdob_core.selfcheck.TRIMMED
  var TRIM = /^[ \t\n\r\f\v\u00a0\u202f]+|[ \t\n\r\f\v\u00a0\u202f]+$/g;

  function parseAnswer(text) {
    var s = String(text).replace(TRIM, "").replace(/\u2212/g, "-").replace(/,/g, ".");
    if (!ANSWER.test(s)) return null;
    var value = Number(s);
    return isFinite(value) ? value : null;
  }

  function judge(answer, expected, tolerance) {
    if (answer === null) return "invalid";
    if (Math.abs(answer - expected) <= tolerance) return "right";
    return answer < expected ? "too low" : "too high";
  }

  var MESSAGES = {
    "invalid": "Please type a number, for example 0.25 or 1.5e-3.",
    "right": "Right: within the stated tolerance.",
    "too low": "Not quite: your answer is too low. Try the hint.",
    "too high": "Not quite: your answer is too high. Try the hint."
  };

  function setUp(box) {
    var form = box.querySelector("form");
    var input = box.querySelector("input");
    var result = box.querySelector(".ehdob-selfcheck-result");
    var hint = box.querySelector("details.ehdob-selfcheck-hint");
    var expected = Number(box.getAttribute("data-expected"));
    var tolerance = Number(box.getAttribute("data-tolerance"));
    if (!form || !input || !result) return;
    form.addEventListener("submit", function (event) {
      event.preventDefault();
      var verdict = judge(parseAnswer(input.value), expected, tolerance);
      box.setAttribute("data-verdict", verdict);
      result.textContent = MESSAGES[verdict];
      input.setAttribute("aria-invalid", verdict === "right" ? "false" : "true");
      if ((verdict === "too low" || verdict === "too high") && hint) hint.open = true;
    });
  }

  var api = { parseAnswer: parseAnswer, judge: judge, ANSWER_PATTERN: ANSWER_PATTERN };
  if (typeof module !== "undefined" && module.exports) {   // node (tests/test_selfcheck.py)
    module.exports = api;
    return;
  }
  window.ehdobSelfcheck = api;
  function init() {
    Array.prototype.forEach.call(document.querySelectorAll(".ehdob-selfcheck[data-expected]"), setUp);
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
  else init();
})();
