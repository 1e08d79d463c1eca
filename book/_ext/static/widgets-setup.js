// Loaded on pages with widgets, after require.js and before the widget manager
// (html-manager/embed-amd.js); added by _ext/reader_view.py.
(function () {
  "use strict";
  var here = document.currentScript.src;
  var staticRoot = here.slice(0, here.lastIndexOf("/") + 1);

  // 1. The manager loads its fonts from beside its own module, which require.js
  //    would place below the page's folder: point it at _static/html-manager/.
  window.require.config({
    paths: { "@jupyter-widgets/html-manager/dist": staticRoot + "html-manager" },
  });

  // 2. ipywidgets typesets the math in widget labels with the MathJax 2 API
  //    (MathJax.Hub.Queue); the book loads MathJax 3, which has no Hub.
  var pending = [];
  function typeset(el) {
    var mj = window.MathJax;
    if (mj && mj.typesetPromise && mj.startup && mj.startup.promise) {
      mj.startup.promise.then(function () {
        return mj.typesetPromise([el]);
      });
    } else {
      pending.push(el);
    }
  }
  var hub = {
    Queue: function () {
      for (var i = 0; i < arguments.length; i++) {
        var job = arguments[i];
        if (Array.isArray(job) && job[0] === "Typeset" && job[2]) typeset(job[2]);
      }
    },
  };
  var config = (window.MathJax = window.MathJax || {});
  if (config.version) {
    config.Hub = hub; // MathJax 3 already loaded
    return;
  }
  config.Hub = hub;
  config.startup = config.startup || {};
  var ready = config.startup.ready;
  config.startup.ready = function () {
    if (ready) ready();
    else window.MathJax.startup.defaultReady();
    window.MathJax.Hub = hub;
    window.MathJax.startup.promise.then(function () {
      var els = pending;
      pending = [];
      return els.length ? window.MathJax.typesetPromise(els) : null;
    });
  };
})();
