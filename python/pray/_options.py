"""Keyword arguments written as ``pray render`` options.

Each keyword is the CLI option of the same name in snake_case
(``virtual_devices=4`` is ``--virtual-devices 4``); its value is written as
the CLI reads it: numbers exactly (``repr`` of a float reads back as the
same double), sequences comma-separated, ``True`` for a flag.  The C++ side
parses the result with the CLI's own declarations (app/render_cli.h), so
names, defaults and error messages are the CLI's.  pyvista's names for the
options it shares with pray (``add_volume``'s ``scalars``, ``cmap``,
``clim``) are accepted too.
"""

import numbers
import os

from . import _pray

# pyvista's Plotter.add_volume names for pray's options.
ALIASES = {"cmap": "tf", "clim": "range", "scalars": "field"}

# The options that build the mesh (pray.Mesh takes them), not a frame.
MESH_OPTIONS = ("field", "cell_to_point", "range", "repair")

# What an option of the CLI is in Python, when not a keyword of render().
ELSEWHERE = {
    "mesh": "give the mesh as render's first argument (a path, arrays, meshio, pyvista or VTK)",
    "scene": "pray.scene('cube:32') makes a built-in scene",
    "out": "pray.save(image, path) writes the image",
    "half": "pray.save(image, path, half=True) writes 16-bit half channels",
    "background": "pray.save(image, path, background=(r, g, b)) composites 8-bit files over "
    "it (the image itself is premultiplied RGBA)",
    "stats": "mesh.last_stats is the last frame's stats.json",
    "frames": "render() renders one frame: frame=F picks frame F of the path (stride degrees "
    "apart)",
    "camera": "give camera= a .pvcc path, a dict of vtkCamera fields or a pyvista camera",
    "camera_position": "camera={'position': (x, y, z)}",
    "camera_focal_point": "camera={'focal_point': (x, y, z)}",
    "camera_view_up": "camera={'view_up': (x, y, z)}",
    "camera_view_angle": "camera={'view_angle': degrees}",
    "camera_parallel_scale": "camera={'parallel_scale': s}",
    "size": "size=(width, height) or size=N",
    "width": "size=(width, height)",
    "height": "size=(width, height)",
}

# pyvista names whose pray option does not exist: what to do instead.
NOT_IN_PRAY = {
    "opacity": "pray's opacity is the transfer function's: give tf= a preset or a .tf file "
    "(lines of s r g b a, a the extinction per opacity unit distance before density)",
}

_names = None
_default_tf = False


def default_tf():
    """render()'s transfer function when none is given: viridis where pray
    has it as a preset, else None (the CLI's default)."""
    global _default_tf
    if _default_tf is False:
        _default_tf = next((name for name in _pray.transfer_function_presets()
                            if name.lower() == "viridis" or name.lower().startswith("viridis ")),
                           None)
    return _default_tf


def option_names():
    """The CLI's render options as keywords ("density", "step_cap", ...)."""
    global _names
    if _names is None:
        _names = sorted({n[2:].replace("-", "_") for n in _pray.option_names()} - {"help"})
    return _names


def number(value):
    """A number as the CLI reads it back exactly."""
    if isinstance(value, bool):
        raise TypeError(f"{value!r} is not a number")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    raise TypeError(f"{value!r} is not a number")


def value_text(name, value):
    """`value` of option `name` as the text the CLI takes."""
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    if isinstance(value, numbers.Number):
        return number(value)
    try:
        items = list(value)
    except TypeError:
        raise TypeError(f"{name}={value!r}: not a string, a number or a sequence of numbers")
    return ",".join(number(v) for v in items)


def cli_arguments(options):
    """The `pray render` arguments of keyword options (None: not given)."""
    names = set(option_names())
    args = []
    for key, value in options.items():
        if value is None:
            continue
        name = ALIASES.get(key, key)
        if name in NOT_IN_PRAY and name not in names:
            raise NotImplementedError(f"{key}=: {NOT_IN_PRAY[name]}")
        if name in ELSEWHERE:
            raise TypeError(f"{key}=: not a keyword of render(): {ELSEWHERE[name]}")
        if name not in names:
            raise TypeError(f"unexpected keyword argument {key!r}: pray render has no "
                            f"--{name.replace('_', '-')} (pray.options() lists them)")
        flag = "--" + name.replace("_", "-")
        if name == "cull" and isinstance(value, bool):
            value = "on" if value else "off"
        if isinstance(value, bool):
            if value:
                args.append(flag)
            continue
        args += [flag, value_text(key, value)]
    return args


def size_arguments(size):
    if size is None:
        return []
    if isinstance(size, numbers.Integral) and not isinstance(size, bool):
        return ["--width", number(size), "--height", number(size)]
    try:
        width, height = size
    except (TypeError, ValueError):
        raise TypeError(f"size={size!r}: (width, height) or one side N")
    return ["--width", number(width), "--height", number(height)]
