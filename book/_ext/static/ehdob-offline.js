/* The book opened from the disk (file://): book/_ext/ehdob_web.py, tests/test_offline.py.
 * Sphinx's search page fetch()es every result page to show a summary; browsers refuse
 * fetch() of file:// URLs ("Failed to fetch", a console error per result). From the disk
 * the results are listed without summaries; over http nothing changes. */
(function () {
  "use strict";
  if (window.location.protocol === "file:" && typeof DOCUMENTATION_OPTIONS !== "undefined") {
    DOCUMENTATION_OPTIONS.SHOW_SEARCH_SUMMARY = false;
  }
})();
