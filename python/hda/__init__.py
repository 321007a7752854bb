"""hda in Python: the hybrid damping assistant's library (libhda) called in-process
through ctypes, never the hda command.

    import hda
    doc = hda.analyze("beam.yaml")            # the dict of `hda analyze --json`
    f = hda.modes("beam.yaml")                # bending frequencies, Hz (numpy)
    H = hda.frf("beam.yaml", [10.0, 20.0])    # receptance, m/N (complex numpy)
    d = hda.design("beam.yaml")               # the dict of `hda design --json`
    v = hda.verify("layout.yaml")             # the dict of `hda verify --json`

A config is a path or a dict (written to libhda as JSON text, which its YAML
reader reads).  Errors raise HdaError with libhda's located message and the
exit status the hda command would give.  See docs/python.md."""

import ctypes
import json
import os

import numpy as np

from . import _lib

__all__ = ["HdaError", "analyze", "modes", "frf", "design", "verify", "recommend", "library_path"]
__version__ = "0.1.0"


class HdaError(Exception):
    """A libhda failure: message is the located message ("beam.yaml:4:3: ..."),
    status the hda command's exit status (2 bad input, 3 numerical failure,
    4 plugin error)."""

    def __init__(self, message, status):
        super().__init__(message)
        self.message = message
        self.status = status

    def __str__(self):
        return f"{self.message} (exit status {self.status})"


_state = {}


def _libhda():
    if "lib" not in _state:
        path = _lib.find_library()
        lib = _lib.load(path)
        # Warnings go to stderr as the command prints them; HDA_QUIET=1 hides them.
        if os.environ.get("HDA_QUIET") == "1":
            lib.hda_set_verbosity(-1)
        _state["lib"], _state["path"] = lib, path
    return _state["lib"]


def library_path():
    """The libhda.so this package loaded."""
    _libhda()
    return _state["path"]


def _prefix_dirs():
    """The data and plugin directories beside the library: LIB/../share/hda and
    LIB/hda/plugins, as in the build tree and an install; $HDA_DATADIR and
    $HDA_PLUGIN_PATH (colon-separated) override them."""
    libdir = os.path.dirname(os.path.abspath(library_path()))
    datadir = os.environ.get("HDA_DATADIR") or os.path.join(os.path.dirname(libdir), "share", "hda")
    plugins = os.environ.get("HDA_PLUGIN_PATH") or os.path.join(libdir, "hda", "plugins")
    return datadir, plugins


def _fail(status):
    lib = _libhda()
    msg = lib.hda_errmsg().decode("utf-8", "replace")
    raise HdaError(msg, lib.hda_exit_status(status))


def _config_args(config):
    """(config_file, config_text) of a path or a dict."""
    if isinstance(config, dict):
        return None, json.dumps(config)
    if isinstance(config, (str, os.PathLike)):
        return os.fspath(config), None
    raise TypeError(f"a config is a path or a dict, not {type(config).__name__}")


def _enc(s):
    return None if s is None else s.encode()


_libc = ctypes.CDLL(None)
_libc.free.argtypes = [ctypes.c_void_p]


def _document(command, config, options=None):
    """The dict of `hda COMMAND --json` on config, with libhda's document
    writer (hda_document_json).  Failing rules (exit status 1 of design and
    verify) are no error: the document's rules[] say which."""
    lib = _libhda()
    datadir, plugins = _prefix_dirs()
    cfile, ctext = _config_args(config)
    opts = None if not options else json.dumps({k: v for k, v in options.items() if v is not None})
    out = ctypes.c_void_p()
    n = ctypes.c_size_t()
    lib.hda_error_clear()
    rc = lib.hda_document_json(_enc(command), _enc(cfile if cfile else "<dict>"), _enc(ctext),
                               _enc(datadir), _enc(plugins), _enc(opts), ctypes.byref(out),
                               ctypes.byref(n))
    if rc not in (0, 1):
        _fail(rc)
    try:
        text = ctypes.string_at(out.value, n.value).decode()
    finally:
        _libc.free(out)
    return json.loads(text)


def analyze(config, modes=None):
    """`hda analyze --json` as a dict: per mode the frequencies, the loss
    factors (mse, complex, half_power) and the energy per layer; the masses;
    each patch's report."""
    return _document("analyze", config, {"modes": modes})


def design(config, jobs=None):
    """`hda design --json` as a dict (jobs: threads evaluating candidates)."""
    return _document("design", config, {"jobs": jobs})


def verify(config):
    """`hda verify --json` as a dict: the layout's rules and loss factors."""
    return _document("verify", config)


def recommend(config):
    """`hda recommend --json` as a dict."""
    return _document("recommend", config)


class _Model:
    """A config's model with its plugins, checked as analyze checks it; freed on exit."""

    def __init__(self, config):
        self.lib = _libhda()
        # OpenBLAS at one thread while the model lives, as the hda command
        # holds it: the numbers are then the command's to the last digit.
        self.lib.hda_blas_serial_begin()
        self.plugins = _lib.Plugins()
        self.cfg = ctypes.c_void_p()
        self.model = ctypes.c_void_p()
        datadir, plugins = _prefix_dirs()
        cfile, ctext = _config_args(config)
        lib = self.lib
        lib.hda_error_clear()
        rc = lib.hda_plugins_load_dirs(ctypes.byref(self.plugins), _enc(plugins))
        if not rc:
            rc = (lib.hda_config_load_string(_enc(ctext), b"<dict>", _enc(datadir), ctypes.byref(self.cfg))
                  if ctext is not None else
                  lib.hda_config_load(_enc(cfile), _enc(datadir), ctypes.byref(self.cfg)))
        if not rc:
            rc = lib.hda_model_from_config_subset(self.cfg, ctypes.byref(self.plugins), None, 1,
                                                  ctypes.byref(self.model))
        self.rc = rc

    def __enter__(self):
        if self.rc:
            try:
                _fail(self.rc)
            finally:
                self.close()
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self.model:
            self.lib.hda_model_free(self.model)
            self.model = ctypes.c_void_p()
        if self.cfg:
            self.lib.hda_config_free(self.cfg)
            self.cfg = ctypes.c_void_p()
        self.lib.hda_plugins_unload(ctypes.byref(self.plugins))
        self.lib.hda_blas_serial_end()


def modes(config, n=None):
    """The bending modes' frequencies in Hz, lowest first, as a numpy array:
    the frequency_hz of `hda modes --json`'s bending entries (n modes; None:
    the config's analysis.modes).  Moduli at the first mode's own frequency."""
    with _Model(config) as m:
        table = _lib.ModeTable()
        rc = m.lib.hda_mode_table_solve(m.model, int(n or 0), 0, ctypes.byref(table))
        try:
            if rc:
                _fail(rc)
            md = table.modes.contents
            f = [md.freq_hz[i] for i in range(md.n) if md.kind[i] == 0]
        finally:
            m.lib.hda_mode_table_free(ctypes.byref(table))
    return np.array(f, dtype=float)


def frf(config, freqs, open_loop=False):
    """The receptance w(response_at) / F(force_at) in m/N at the frequencies
    freqs (Hz), every active loop closed unless open_loop, as a complex numpy
    array: `hda frf`'s magnitude_m_per_n is abs() of it, phase_deg
    np.degrees(np.angle()) of it."""
    f = np.ascontiguousarray(np.asarray(freqs, dtype=float).ravel())
    if f.size == 0:
        raise ValueError("frf: no frequencies")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frf: the frequencies must be finite and positive, in Hz")
    H = np.zeros(f.size, dtype=np.complex128)
    with _Model(config) as m:
        rc = m.lib.hda_frf_response(m.model, 0 if open_loop else 1, int(f.size),
                                    f.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                    H.ctypes.data_as(ctypes.c_void_p))
        if rc:
            _fail(rc)
    return H
