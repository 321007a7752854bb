"""Finds and loads libhda.so and declares the C functions the package calls."""

import ctypes
import ctypes.util
import os

# The prefix hda installs under by default (Makefile PREFIX).
_INSTALLED = ("/usr/local/lib/libhda.so", "/usr/lib/libhda.so")


def _build_tree_library():
    """build/lib/libhda.so in the working directory or one of its parents."""
    d = os.path.abspath(os.getcwd())
    while True:
        p = os.path.join(d, "build", "lib", "libhda.so")
        if os.path.isfile(p):
            return p
        parent = os.path.dirname(d)
        if parent == d:
            return None
        d = parent


def find_library():
    """The libhda.so to load: $HDA_LIBRARY, else the build tree the working
    directory is in, else the installed one.  Raises OSError when none."""
    env = os.environ.get("HDA_LIBRARY")
    if env:
        if not os.path.isfile(env):
            raise OSError(f"HDA_LIBRARY={env}: no such file")
        return env
    p = _build_tree_library()
    if p:
        return p
    for p in _INSTALLED:
        if os.path.isfile(p):
            return p
    p = ctypes.util.find_library("hda")
    if p:
        return p
    raise OSError("libhda.so not found: set HDA_LIBRARY, run from an hda build tree, "
                  "or install hda (make install)")


class Plugins(ctypes.Structure):
    """hda_plugins (hda/plugin.h): the loaded plugins, opaque but for its size."""
    _fields_ = [("n", ctypes.c_int), ("plugin", ctypes.c_void_p),
                ("nbroken", ctypes.c_int), ("broken", ctypes.c_void_p)]


class Modes(ctypes.Structure):
    """hda_modes (hda/model.h)."""
    _fields_ = [("n", ctypes.c_int), ("ndof", ctypes.c_int),
                ("lambda_", ctypes.POINTER(ctypes.c_double)),
                ("freq_hz", ctypes.POINTER(ctypes.c_double)),
                ("phi", ctypes.POINTER(ctypes.c_double)),
                ("kind", ctypes.POINTER(ctypes.c_int)),
                ("f_ref", ctypes.c_double)]


class ModeTable(ctypes.Structure):
    """hda_mode_table (hda/document.h)."""
    _fields_ = [("modes", ctypes.POINTER(Modes)), ("lobes", ctypes.c_void_p),
                ("nlobes", ctypes.POINTER(ctypes.c_int))]


def load(path):
    # RTLD_GLOBAL: libhda's symbols resolve for the plugins it dlopens, as they
    # do in the hda command, which links libhda (cld.so calls hda_design_cands).
    lib = ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
    c_char_p, c_int, c_void_p = ctypes.c_char_p, ctypes.c_int, ctypes.c_void_p
    sig = {
        "hda_document_json": (c_int, [c_char_p, c_char_p, c_char_p, c_char_p, c_char_p, c_char_p,
                                      ctypes.POINTER(c_void_p), ctypes.POINTER(ctypes.c_size_t)]),
        "hda_errmsg": (c_char_p, []),
        "hda_exit_status": (c_int, [c_int]),
        "hda_error_clear": (None, []),
        "hda_set_verbosity": (None, [c_int]),
        "hda_blas_serial_begin": (None, []),
        "hda_blas_serial_end": (None, []),
        "hda_config_load": (c_int, [c_char_p, c_char_p, ctypes.POINTER(c_void_p)]),
        "hda_config_load_string": (c_int, [c_char_p, c_char_p, c_char_p, ctypes.POINTER(c_void_p)]),
        "hda_config_free": (None, [c_void_p]),
        "hda_plugins_load_dirs": (c_int, [ctypes.POINTER(Plugins), c_char_p]),
        "hda_plugins_unload": (None, [ctypes.POINTER(Plugins)]),
        "hda_model_from_config_subset": (c_int, [c_void_p, ctypes.POINTER(Plugins), c_void_p, c_int,
                                                 ctypes.POINTER(c_void_p)]),
        "hda_model_free": (None, [c_void_p]),
        "hda_mode_table_solve": (c_int, [c_void_p, c_int, c_int, ctypes.POINTER(ModeTable)]),
        "hda_mode_table_free": (None, [ctypes.POINTER(ModeTable)]),
        "hda_frf_response": (c_int, [c_void_p, c_int, c_int, ctypes.POINTER(ctypes.c_double),
                                     c_void_p]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    return lib
