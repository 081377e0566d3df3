"""A picture of the linkage (``kinacc draw``): a 3D skeleton at an instant, or animated.

What is drawn comes from forward kinematics of the solved configuration
(:func:`kinacc.solve.kinematics.configuration`), so a mistyped DH row or a wrong pair point shows
as a link where none should be:

* each pair as a short arrow along its axis from the origin of its axis frame, labelled with
  its name; the fixed link's pairs with a triangle; a P pair as an arrow along its sliding
  direction where the slider is (at the slider's other pairs, e.g. the pin of a slider-crank);
* each link as segments between the axis points of its pairs — a terminal link (an arm's base
  or end-effector) also to its frame's origin (and the tool point); a link with three or more
  pairs as the polygon of their points;
* optionally (``--frames``) every link frame as an x/y/z triad.

The view is chosen from the geometry: a linkage whose points lie in a plane is seen from the
side of that plane's normal, tilted by :data:`PLANAR_TILT` so that the pair axes show; a spatial
one from the usual oblique view. The axes are equal in scale (a cube around every drawn point
over the instants drawn).

The artists carry ``gid`` names (``pair:NAME`` for an axis arrow, its first point on the axis;
``link:NAME`` for a link's segments), so that a test reads the drawn positions from the figure
instead of its pixels.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.record import frozen
from ..solve.kinematics import configuration

#: Arrow length of a pair axis, as a fraction of the drawing's size.
AXIS_FRACTION = 0.14
#: Length of a link frame's triad, as a fraction of the drawing's size.
FRAME_FRACTION = 0.09
#: Degrees the view of a planar linkage is tilted from its plane's normal.
PLANAR_TILT = 35.0
#: A planar linkage whose plane is a coordinate plane is drawn in a box this thin across it
#: (the scale stays equal: the limits across the plane shrink by the same factor).
PLANAR_DEPTH = 0.3
#: Spread (least over largest principal extent of the points) below which a linkage is planar.
PLANAR_SPREAD = 1e-6
#: The oblique view of a spatial linkage (matplotlib's elevation and azimuth, degrees).
SPATIAL_VIEW = (22.0, -58.0)
#: Frames of an animation by default, and its frame rate.
ANIMATION_STEPS = 60
FPS = 15
#: Resolution: PNG drawings, GIF frames (dots per inch).
DPI = 120
GIF_DPI = 72
COLOURS = {"link": "#1f77b4", "fixed": "#555555", "axis": "#d62728", "slide": "#9467bd",
           "x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}


@frozen
class Skeleton:
    """What is drawn of a linkage at N instants (ground frame, the file's length unit).

    Attributes
    ----------
    t : ndarray, shape (N,)
    joints : ndarray, shape (N, n, 3)
        A point on each pair's axis: the origin of its axis frame (for a P pair, where the
        slider is: the mean of the slider's other pair points).
    axes : ndarray, shape (N, n, 3)
        Unit direction of each pair's axis (the sliding direction of a P pair).
    links : dict of str → ndarray, shape (N, m, 3)
        The polyline of each link.
    poses : dict of str → ndarray, shape (N, 4, 4)
        ``ground2link`` of each link.
    """

    t: np.ndarray
    joints: np.ndarray
    axes: np.ndarray
    links: dict
    poses: dict


def skeleton(result) -> Skeleton:
    """The skeleton of ``result``'s linkage at each of its samples (module docstring)."""
    linkage = result.linkage
    poses, frames = configuration(linkage, result.q)
    joints = np.array(frames[..., :3, 3])
    axes = frames[..., :3, 2]
    for j, pair in enumerate(linkage.pairs):
        if pair.kind != "P":
            continue
        # a slide has a direction, not a line: draw it where the slider is, at the child's
        # other pairs (the pin of a slider-crank), rather than at an arbitrary frame origin
        others = [i for i, p in enumerate(linkage.pairs) if i != j and pair.child in
                  (p.parent, p.child) and p.kind != "P"]
        if others:
            joints[:, j] = np.mean([frames[:, i, :3, 3] for i in others], axis=0)
    links = {}
    for link in linkage.links:
        on = [j for j, pair in enumerate(linkage.pairs) if link in (pair.parent, pair.child)]
        points = [joints[:, j] for j in on]
        if len(on) == 1:
            # terminal link: from its pair to its frame origin (and on to the tool point)
            points.append(np.asarray(poses[link][:, :3, 3]))
            if link == linkage.end_effector and linkage.tool is not None:
                tool = np.asarray(poses[link]) @ np.asarray(linkage.tool)
                points.append(tool[:, :3, 3])
        elif len(on) >= 3:
            points.append(points[0])
        links[link] = _without_repeats(np.stack(points, axis=1))
    return Skeleton(np.asarray(result.t), joints, axes, links,
                    {k: np.asarray(v) for k, v in poses.items()})


def _without_repeats(polyline):
    """Drop points that coincide (at every instant) with the one before (a DH link of zero
    length, a frame origin on the pair's axis)."""
    keep = [0]
    for i in range(1, polyline.shape[1]):
        step = np.linalg.norm(polyline[:, i] - polyline[:, keep[-1]], axis=-1)
        if np.max(step) > 1e-9 * (1.0 + np.max(np.abs(polyline))):
            keep.append(i)
    return polyline[:, keep]


def _extent(sk: Skeleton):
    """Centre and half-size of a cube holding every drawn point at every instant."""
    points = np.concatenate([sk.joints.reshape(-1, 3)]
                            + [p.reshape(-1, 3) for p in sk.links.values()])
    low, high = points.min(axis=0), points.max(axis=0)
    half = 0.5 * float(np.max(high - low))
    half = half if half > 0 else 1.0
    return 0.5 * (low + high), 1.15 * half


def plane_normal(sk: Skeleton):
    """The unit normal of the plane that holds every drawn point (z-side up), or None for a
    spatial linkage."""
    points = np.concatenate([sk.joints.reshape(-1, 3)]
                            + [p.reshape(-1, 3) for p in sk.links.values()])
    centred = points - points.mean(axis=0)
    _, spread, directions = np.linalg.svd(centred, full_matrices=False)
    if len(spread) < 3 or spread[0] == 0 or spread[2] > PLANAR_SPREAD * spread[0]:
        return None
    normal = directions[2]
    if normal[2] < 0 or (normal[2] == 0 and normal[1] > 0):
        normal = -normal
    return normal


def view_angles(sk: Skeleton) -> tuple:
    """(elevation, azimuth) in degrees: a planar linkage seen from its normal's side, tilted
    by :data:`PLANAR_TILT`; a spatial one from :data:`SPATIAL_VIEW`."""
    normal = plane_normal(sk)
    if normal is None:
        return SPATIAL_VIEW
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, float(normal[2])))))
    azimuth = math.degrees(math.atan2(normal[1], normal[0]))
    if elevation > 89.0:      # seen from above: tilt towards −y (ground line in front)
        return 90.0 - PLANAR_TILT, -90.0
    return elevation - PLANAR_TILT if elevation > PLANAR_TILT else elevation + PLANAR_TILT, azimuth


def _title(linkage, t) -> str:
    return f"{linkage.name} at t = {t:.6g} s"


def drawing_figure(result, k: int = 0, frames: bool = False, extent=None):
    """A Figure with the skeleton of ``result`` at sample ``k`` (module docstring).

    Parameters
    ----------
    result : Result
    k : int
        The sample drawn.
    frames : bool
        Also draw every link frame's x/y/z triad.
    extent : (centre, half), optional
        The cube shown (default: around this sample's points).

    Returns
    -------
    figure : matplotlib.figure.Figure
        ``figure.kinacc_skeleton`` holds the :class:`Skeleton` drawn, ``figure.kinacc_update(k)``
        redraws it at another sample of it.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    sk = skeleton(result)
    linkage = result.linkage
    figure = Figure(figsize=(6.0, 5.6), layout="constrained")
    FigureCanvasAgg(figure)
    ax = figure.add_subplot(projection="3d")
    centre, half = extent if extent is not None else _extent(_at(sk, k))
    size = 2.0 * half
    artists = {}
    for link, polyline in sk.links.items():
        if link not in linkage.real_links:      # a joint's virtual link: drawn as its joint
            continue
        fixed = link == linkage.fixed
        (line,) = ax.plot(*polyline[k].T, color=COLOURS["fixed" if fixed else "link"],
                          linewidth=2.6 if not fixed else 2.0, linestyle="-" if not fixed else "--",
                          solid_capstyle="round", gid=f"link:{link}", zorder=2)
        artists[f"link:{link}"] = (line, lambda i, p=polyline: p[i])
        label_at = polyline[k].mean(axis=0)
        if not fixed and polyline.shape[1] > 1:
            text = ax.text(*label_at, f" {link}", fontsize=7.5, color=COLOURS["link"],
                           alpha=0.85)
            artists[f"text:{link}"] = (text, lambda i, p=polyline: p[i].mean(axis=0))
    length = AXIS_FRACTION * size
    for j, pair in enumerate(linkage.pairs):
        colour = COLOURS["slide" if pair.kind == "P" else "axis"]
        joint = linkage.joint_of.get(j)
        if joint is not None and joint.kind == "S":
            if j == joint.components[0]:      # a ball joint: its centre, once, by its name
                (ball,) = ax.plot(*sk.joints[k, j, :, None], marker="o", markersize=7,
                                  color=colour, zorder=5, markeredgecolor="white",
                                  markeredgewidth=0.6, gid=f"joint:{joint.name}")
                text = ax.text(*sk.joints[k, j], f"  {joint.name}", fontsize=8.5, color=colour,
                               weight="bold", zorder=6)
                artists[f"joint:{joint.name}"] = (ball, lambda i, j=j: sk.joints[i, j][None])
                artists[f"label:{joint.name}"] = (text, lambda i, j=j: sk.joints[i, j])
            continue
        label = pair.name if joint is None else (joint.name if j == joint.components[0] else "")

        def arrow(i, j=j):
            return np.stack([sk.joints[i, j], sk.joints[i, j] + length * sk.axes[i, j]])

        (line,) = ax.plot(*arrow(k).T, color=colour, linewidth=1.8, gid=f"pair:{pair.name}",
                          zorder=4)
        (head,) = ax.plot(*arrow(k)[1:].T, marker="o", markersize=3.2, color=colour, zorder=4)
        grounded = linkage.fixed in (pair.parent, pair.child)
        (base,) = ax.plot(*sk.joints[k, j, :, None], marker="^" if grounded else "o",
                          markersize=7 if grounded else 5, color=colour, zorder=5,
                          markeredgecolor="white", markeredgewidth=0.6)
        text = ax.text(*(sk.joints[k, j] + 1.1 * length * sk.axes[k, j]), f" {label}",
                       fontsize=8.5, color=colour, weight="bold", zorder=6)
        artists[f"pair:{pair.name}"] = (line, arrow)
        artists[f"head:{pair.name}"] = (head, lambda i, a=arrow: a(i)[1:])
        artists[f"base:{pair.name}"] = (base, lambda i, j=j: sk.joints[i, j][None])
        artists[f"label:{pair.name}"] = (text, lambda i, a=arrow: a(i)[0] + 1.1 * (a(i)[1] - a(i)[0]))
    if frames:
        triad = FRAME_FRACTION * size
        for link, pose in sk.poses.items():
            for c, axis_name in enumerate("xyz"):
                def segment(i, pose=pose, c=c):
                    origin = pose[i, :3, 3]
                    return np.stack([origin, origin + triad * pose[i, :3, c]])

                (line,) = ax.plot(*segment(k).T, color=COLOURS[axis_name], linewidth=1.0,
                                  alpha=0.8, gid=f"frame:{link}:{axis_name}", zorder=3)
                artists[f"frame:{link}:{axis_name}"] = (line, segment)
    box = np.ones(3)
    normal = plane_normal(sk)
    if normal is not None and np.max(np.abs(normal)) > 1.0 - 1e-9:
        box[int(np.argmax(np.abs(normal)))] = PLANAR_DEPTH
    for setter, c in ((ax.set_xlim, 0), (ax.set_ylim, 1), (ax.set_zlim, 2)):
        setter(centre[c] - box[c] * half, centre[c] + box[c] * half)
    ax.set_box_aspect(tuple(box))
    elevation, azimuth = view_angles(sk)
    ax.view_init(elev=elevation, azim=azimuth)
    unit = linkage.length_unit
    for setter, name in ((ax.set_xlabel, "x"), (ax.set_ylabel, "y"), (ax.set_zlabel, "z")):
        setter(f"{name} [{unit}]", fontsize=8, labelpad=-2)
    ax.tick_params(labelsize=7, pad=0)
    title = figure.suptitle(_title(linkage, sk.t[k]), fontsize=11, weight="bold")
    figure.text(0.5, 0.01, "arrows: pair axes (▲ on the fixed link); lines: links; dashed: "
                "the fixed link", ha="center", fontsize=7.5, color="#444444")

    def update(i):
        for artist, where in artists.values():
            data = where(i)
            if hasattr(artist, "set_data_3d"):
                artist.set_data_3d(*np.atleast_2d(data).T)
            else:
                artist.set_position_3d(data)
        title.set_text(_title(linkage, sk.t[i]))
        return [a for a, _ in artists.values()]

    figure.kinacc_skeleton = sk
    figure.kinacc_update = update
    return figure


def _at(sk: Skeleton, k: int) -> Skeleton:
    return Skeleton(sk.t[k:k + 1], sk.joints[k:k + 1], sk.axes[k:k + 1],
                    {name: p[k:k + 1] for name, p in sk.links.items()},
                    {name: p[k:k + 1] for name, p in sk.poses.items()})


def save_drawing(figure, path) -> None:
    """Write a drawing (PNG, SVG or PDF by suffix) whole or not at all."""
    from .plot import save

    save(figure, path)


def save_animation(result, path, frames: bool = False, fps: int = FPS) -> None:
    """Write a GIF of the skeleton over every sample of ``result`` (matplotlib's animation
    with the Pillow writer), the view and scale fixed over the motion; the file is replaced
    only when complete."""
    import os
    import tempfile

    from matplotlib.animation import FuncAnimation, PillowWriter

    from .atomic import atomic_write

    sk = skeleton(result)
    figure = drawing_figure(result, 0, frames, extent=_extent(sk))
    animation = FuncAnimation(figure, figure.kinacc_update, frames=len(sk.t), blit=False)
    folder = os.path.dirname(os.path.abspath(path))
    descriptor, temporary = tempfile.mkstemp(suffix=".gif", dir=folder, prefix=".kinacc-")
    os.close(descriptor)
    try:
        animation.save(temporary, writer=PillowWriter(fps=fps), dpi=GIF_DPI)

        def copy(handle):
            with open(temporary, "rb") as source:
                handle.write(source.read())

        atomic_write(path, copy, binary=True)
    finally:
        os.unlink(temporary)


def draw(linkage, motion, at=None, output=None, animate=None, steps: int = ANIMATION_STEPS,
         frames: bool = False, branch=None) -> None:
    """``kinacc draw``: the skeleton at instant ``at`` (default: the motion's start) to
    ``output``, and/or animated over ``steps`` instants of the whole motion to ``animate``.

    Paths are checked before the analysis runs.

    Raises
    ------
    InputError
        Neither path given, a path that cannot be written or has the wrong suffix, ``at``
        outside the motion.
    """
    from ..analysis import analyse
    from ..core.errors import InputError
    from .atomic import check_output_path
    from .plot import check_path

    if output is None and animate is None:
        raise InputError("nothing to draw to: give -o PATH (.png, .svg, .pdf) and/or "
                         "--animate PATH.gif")
    if output is not None:
        check_path(output, "--output")
    if animate is not None:
        if not str(animate).lower().endswith(".gif"):
            raise InputError(f"--animate {animate}: an animation is a .gif file")
        try:
            check_output_path(animate, (".gif",))
        except InputError as error:
            raise InputError(f"--animate {animate}: {error.args[0]}") from None
    try:
        if output is not None:
            t = motion.grid.start if at is None else float(at)
            result = analyse(linkage, motion, at=[t], branch=branch)
            save_drawing(drawing_figure(result, 0, frames), output)
        if animate is not None:
            times = np.linspace(motion.grid.start, motion.grid.stop, steps)
            result = analyse(linkage, motion, at=times, branch=branch)
            save_animation(result, animate, frames)
    except InputError as error:   # --at outside the motion: name the linkage file
        error.file = error.file or linkage.source
        raise
