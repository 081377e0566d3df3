"""The command line: parse, call the library, render. Errors become one line and a status.

Exit status (``cli.md``): 0 success; 1 the analysis cannot be done; 2 bad usage or input.
"""

from __future__ import annotations

import os
import sys

import click

from . import __version__

FORMATS = ("table", "json", "csv")
from .input.limits import MAX_INTERVALS, check_intervals  # noqa: E402  (light: errors only)

EPILOG_SOLVE = """\b
Examples:
  kinacc solve fanuc
  kinacc solve fanuc --at 3.6
  kinacc solve fanuc --at 3.6 --points O3,O6 --scale 1e-3
  kinacc solve four-bar --at 0.35 --links
  kinacc solve four-bar --intervals 8 --per-instant
  kinacc solve linkages/fanuc-200ib.yaml --format csv > fanuc.csv
  kinacc solve four-bar --at 0 --at 0.35 --format json
  kinacc solve four-bar --plot four-bar.pdf --angle-unit deg
  kinacc solve fanuc --format json --output fanuc.json
"""

EPILOG_COMPARE = """\b
Examples:
  kinacc compare fanuc
  kinacc compare fanuc --at 3.6 --plot compare.png --plot-components parts.svg
  kinacc compare four-bar --at 0.35 --format json
  kinacc compare my-arm.yaml --intervals 720 --format csv --quiet
"""

EPILOG_EXAMPLES = """\b
Examples:
  kinacc examples
  kinacc examples fanuc
  kinacc examples four-bar --show > my-linkage.yaml
  kinacc compare four-bar
"""


def output_option(command):
    """``--output/-o PATH`` (``solve``, ``compare``, ``reconcile``, ``check``, ``branches``)."""
    return click.option("--output", "-o", "output", metavar="PATH", default=None,
                        help="Write the table, JSON or CSV to PATH instead of stdout; the file "
                             "is replaced only when complete.")(command)


def branch_option(command):
    """``--branch N|NAME`` (``solve``, ``compare``, ``check``, ``reconcile``)."""
    return click.option("--branch", "branch", metavar="N|NAME",
                        help="Follow solution N (or the named one, e.g. front/up/no-flip) "
                             "of 'kinacc branches' instead of the file's branch.")(command)


def quiet_option(command):
    """``--quiet/-q`` (``solve``, ``compare``, ``reconcile``, ``check``, ``branches``)."""
    return click.option("--quiet", "-q", is_flag=True,
                        help="No progress bar on stderr (for scripts).")(command)


def set_option(command):
    """``--set NAME=VALUE`` (repeatable), on every command that reads a linkage."""
    return click.option("--set", "given", multiple=True, metavar="NAME=VALUE",
                        help="Give the file's parameter NAME this value instead (a number, "
                             "optionally with a unit: crank=45mm); repeatable.")(command)


def given_values(values) -> tuple:
    """``--set`` values → ((name, value text), …) (:func:`kinacc.input.parameters.parse_setting`);
    a name given twice is an input error."""
    from .input.parameters import parse_setting

    pairs = [parse_setting(value) for value in values]
    names = [name for name, _ in pairs]
    for name in names:
        if names.count(name) > 1:
            from .core.errors import InputError

            raise InputError(f"--set {name} is given {names.count(name)} times; give it once")
    return tuple(pairs)


def analysis_options(command):
    """The options shared by ``solve`` and ``compare`` (``cli.md``)."""
    command = set_option(command)
    command = output_option(command)
    command = click.option("--intervals", type=click.IntRange(min=1), metavar="N",
                           help="Override the number of time intervals of the motion's grid "
                                "(the branch is followed along it).")(command)
    command = click.option("--format", "fmt", type=click.Choice(FORMATS), default="table",
                           show_default=True, help="table for people; json or csv for programs.")(command)
    command = click.option("--at", "at", type=InstantType(), multiple=True, metavar="T",
                           help="Report this instant (s; a number or an expression such as "
                                "2*pi); repeatable. Default: every grid instant. Instants off "
                                "the grid are computed exactly.")(command)
    command = click.option("--allow-branch-switch", "allow_switch", is_flag=True,
                           help="Where the motion passes through a singular configuration "
                                "from the branch to another, continue on the other and say so "
                                "(stderr; 'branch_switches' in JSON) instead of stopping.")(command)
    command = branch_option(command)
    command = click.option("--strict-limits", "strict_limits", is_flag=True,
                           help="A pair leaving its range (a URDF <limit>) is an error (exit "
                                "status 1) instead of a warning.")(command)
    command = motion_option(command)
    command = click.argument("linkage", metavar="NAME|FILE")(command)
    return command


def motion_option(command):
    """``--motion FILE``: the motion of a URDF given as NAME|FILE (docs/urdf.md)."""
    return click.option("--motion", "motion", metavar="FILE", default=None,
                        help="With a URDF robot description (.urdf) as FILE: the linkage file "
                             "holding its motion (docs/urdf.md).")(command)


def parse_branch(text):
    """``--branch`` value → :class:`~kinacc.model.motion.Branch` (an integer is an index)."""
    from .model.motion import Branch

    if text is None:
        return None
    text = text.strip()
    if text.lstrip("-").isdigit():
        index = int(text)
        if index < 0:
            raise click.BadParameter("a branch index is 0 or more", param_hint="--branch")
        return Branch(index=index)
    return Branch(name=text)


class InstantType(click.ParamType):
    """``--at``: a number or a constant expression (``2*pi``), parsed as the files are
    (:func:`kinacc.input.values.parse_instant`); the value keeps the text as typed."""

    name = "T"

    def convert(self, value, param, ctx):
        from .core.errors import InputError
        from .input.values import parse_instant

        if isinstance(value, float):
            return value
        try:
            return parse_instant(str(value))
        except InputError as error:
            self.fail(error.args[0].removeprefix(f"--at {str(value).strip()}: "), param, ctx)


class ScaleType(click.ParamType):
    """``--scale``: ``auto`` or a power of ten (:func:`kinacc.report.display.parse_scale`)."""

    name = "auto|1|1e-3|..."

    def convert(self, value, param, ctx):
        from .report.display import parse_scale

        if value is None or isinstance(value, float):
            return value
        try:
            return parse_scale(str(value))
        except ValueError as error:
            self.fail(str(error), param, ctx)


def report_options(command):
    """Display and output options of ``solve`` and ``compare`` (figures, units, progress)."""
    command = quiet_option(command)
    command = click.option("--scale", type=ScaleType(), default="auto", show_default=True,
                           metavar="auto|1|1e-3|…",
                           help="Show accelerations in multiples of this power of ten, e.g. 1e-3 "
                                "for 10⁻³ rad/s²; auto puts the largest in [1, 1000). "
                                "Tables and figures only.")(command)
    command = click.option("--angle-unit", type=click.Choice(("rad", "deg")), default="rad",
                           show_default=True,
                           help="Angle unit of tables and figures (JSON and CSV stay in rad).")(command)
    command = click.option("--plot", type=click.Path(dir_okay=False), metavar="PATH",
                           help="Also write a figure of the whole motion (.png, .svg or .pdf); "
                                "--at instants are marked.")(command)
    return command


def _request(linkage, at, fmt, intervals, branch, plot, angle_unit, scale, quiet, given,
             **extra):
    from .report.display import Display
    from .report.run import Request

    return Request(linkage=linkage, at=tuple(at), fmt=fmt, intervals=intervals,
                   branch=parse_branch(branch), plot=plot, display=Display(angle_unit, scale),
                   quiet=quiet, given=given_values(given), **extra)


#: Young-generation threshold of the garbage collector in a ``kinacc`` process (CPython's
#: default is 700). A ``compare`` run allocates ~10⁵ container objects while importing numpy
#: and its own modules, almost none of them garbage; at 700 the collector runs ~50 times and
#: re-examines them for ~15 ms (a tenth of the process). At 50,000 it runs once or not at all
#: in a short run and still every 50,000 net allocations in a long one, so reference cycles
#: stay bounded (a few MB at most).
GC_YOUNG_THRESHOLD = 50_000


class _Kinacc(click.Group):
    """The command group. Run as the process's command (arguments from ``sys.argv``: the
    ``kinacc`` script, ``python -m kinacc.cli``) it sets :data:`GC_YOUNG_THRESHOLD` first; called
    with explicit arguments (tests, ``CliRunner``, a program embedding it) it leaves the
    interpreter's collector alone."""

    def main(self, args=None, *more, **options):
        if args is None:
            import gc

            gc.set_threshold(GC_YOUNG_THRESHOLD, *gc.get_threshold()[1:])
            _catch_signals()
        if options.get("standalone_mode") is False:  # a program handles click's exceptions
            return super().main(args, *more, **options)
        options.pop("standalone_mode", None)
        try:
            status = super().main(args, *more, standalone_mode=False, **options)
        except click.ClickException as error:
            _usage_error(error)
        except click.exceptions.Abort:  # click's name for Ctrl-C while it parses
            _interrupted(KeyboardInterrupt())
        except (Interrupted, KeyboardInterrupt) as stop:
            _interrupted(stop)
        raise SystemExit(status if isinstance(status, int) else 0)


def _usage_error(error) -> None:
    """A usage error on one line, like every other error (click prints four: Usage, Try,
    a blank line, Error): the problem and where the help is."""
    path = (getattr(getattr(error, "ctx", None), "command_path", None) or "kinacc").split(" ", 1)
    command = " ".join(["kinacc", *path[1:]])  # as typed, also under python -m kinacc
    message = printable(error.format_message()).rstrip(".")
    hint = f" (see '{command} --help')" if isinstance(error, click.UsageError) else ""
    try:
        click.echo(f"kinacc: error: {message}{hint}", err=True)
    except OSError:
        pass
    raise SystemExit(error.exit_code)


class Interrupted(BaseException):
    """A signal that ends the run (SIGTERM, SIGHUP; SIGINT in a ``kinacc`` process), raised in
    the main thread so that every ``finally`` runs: a half-written ``--output`` temporary file is
    removed (:func:`kinacc.report.atomic.atomic_write`) before the process exits with status
    128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_interrupted(signum, frame):
    import signal

    signal.signal(signum, signal.SIG_DFL)  # a second signal ends the process at once
    raise Interrupted(signum)


def _catch_signals() -> None:
    import signal

    from .core.errors import CAUGHT_SIGNALS

    for name in CAUGHT_SIGNALS:
        number = getattr(signal, name, None)
        if number is not None and signal.getsignal(number) is not signal.SIG_IGN:
            signal.signal(number, _raise_interrupted)


def _interrupted(stop) -> None:
    """One short line and the conventional status: 128 + the signal (130 for Ctrl-C)."""
    import signal

    number = stop.signum if isinstance(stop, Interrupted) else signal.SIGINT
    try:
        click.echo("kinacc: interrupted", err=True)
    except (OSError, ValueError):
        pass
    raise SystemExit(128 + int(number))


#: errno values of a write that failed for lack of room or of a device: the output is lost, the
#: run failed (exit 1), the usage was right.
_OUTPUT_ERRNOS = ("ENOSPC", "EDQUOT", "EFBIG", "EIO")


@click.group(cls=_Kinacc, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="kinacc")
def main():
    """Kinematic analysis of spatial linkages: positions, velocities and accelerations by screw
    theory, with the relative joint accelerations beside the "Adams-style" ones that MSC Adams
    and SolidWorks Motion print by default.

    \b
    Examples:
      kinacc compare fanuc --at 3.6
      kinacc solve four-bar --format json
      kinacc examples
      kinacc examples four-bar --show > my-linkage.yaml   (a file to start from)
      python -m kinacc compare fanuc                     (the same, as a module)
    """


@main.command(epilog=EPILOG_SOLVE)
@analysis_options
@report_options
@click.option("--points", multiple=True, metavar="SPEC",
              help="Also report the acceleration of points: O3 is the origin of link 3's frame, "
                   "O6+[0,0,80] a point of link 6 in its frame's coordinates, TCP the tool "
                   "frame's origin; comma-separated, repeatable. Table and JSON.")
@click.option("--links", is_flag=True,
              help="Also report every link's absolute angular velocity ω and acceleration α "
                   "(ground frame) and its frame origin's velocity and acceleration. Table and "
                   "JSON.")
@click.option("--per-instant", "per_instant", is_flag=True,
              help="Without --at, a table per grid instant instead of the summary per pair "
                   "(range, peak |velocity|, peak |α|).")
def solve(linkage, motion, strict_limits, at, fmt, intervals, output, branch, allow_switch, plot,
          angle_unit, scale, quiet, points, links, per_instant, given):
    """Full analysis of a linkage + motion file: pair positions, velocities, accelerations."""
    with errors_to_status():
        from .report import run

        run.solve(_request(linkage, at, fmt, intervals, branch, plot, angle_unit, scale, quiet,
                           given, points=tuple(points), links=links, allow_branch_switch=allow_switch,
                           output=output, motion=motion, strict_limits=strict_limits,
                           per_instant=per_instant))


@main.command(epilog=EPILOG_COMPARE)
@analysis_options
@report_options
@click.option("--plot-components", type=click.Path(dir_okay=False), metavar="PATH",
              help="Also write a figure decomposing α# of each pair into its axial part (= α) "
                   "and the part E perpendicular to the axis.")
def compare(linkage, motion, strict_limits, at, fmt, intervals, output, branch, allow_switch, plot,
            angle_unit, scale, quiet, plot_components, given):
    """Relative joint accelerations beside the Adams-style ones, and why they agree or differ.

    With --at, a table per instant; without, a summary over the whole motion: per pair the
    largest |(|α#| − |α|)|, where it occurs, and how often the two differ by more than 1 %.
    """
    with errors_to_status():
        from .report import run

        run.compare(_request(linkage, at, fmt, intervals, branch, plot, angle_unit, scale, quiet,
                             given, plot_components=plot_components, allow_branch_switch=allow_switch,
                             output=output, motion=motion, strict_limits=strict_limits))


EPILOG_CHECK = """\b
Examples:
  kinacc check fanuc
  kinacc check my-arm.yaml --samples 360
  kinacc check four-bar --format json
  kinacc check four-bar --branch 1
  kinacc check fanuc --intervals 100000 --format csv --output checks.csv --quiet
"""


def output_options(formats=FORMATS):
    """``--format``, ``--output`` and ``--quiet`` of ``check`` and ``branches`` (as ``solve``'s)."""
    def decorate(command):
        command = quiet_option(command)
        command = output_option(command)
        command = click.option("--format", "fmt", type=click.Choice(formats), default="table",
                               show_default=True,
                               help="table for people; json or csv for programs.")(command)
        return command
    return decorate


def _write(output, write) -> None:
    """``write(handle)`` to stdout, or atomically to ``--output`` (checked before any work by
    :func:`_check_output`)."""
    if output is None:
        write(sys.stdout)
        return
    from .report.atomic import atomic_write

    atomic_write(output, write)


def _check_output(output, linkage, motion) -> None:
    """``--output`` writable, and neither the linkage nor the motion file (as for ``solve``:
    :func:`kinacc.report.atomic.check_distinct`)."""
    if output is not None:
        from .input.catalog import resolve
        from .report.atomic import check_distinct, check_output_path

        check_distinct({"--output": output},
                       {"the linkage file": resolve(linkage), "the motion file": motion})
        check_output_path(output)


@main.command(epilog=EPILOG_CHECK)
@click.argument("linkage", metavar="NAME|FILE")
@motion_option
@set_option
@click.option("--samples", type=click.IntRange(min=1), default=None, metavar="N",
              help="Take finite differences around at most N grid instants, spread evenly "
                   "(default 100; the residual and identities are checked at every instant).")
@output_options()
@click.option("--intervals", type=click.IntRange(min=1), metavar="N",
              help="Override the number of time intervals of the motion's grid.")
@branch_option
def check(linkage, motion, given, samples, fmt, output, quiet, intervals, branch):
    """Run the analysis and double-check it by independent routes: residuals, finite
    differences of positions and rates, rotation matrices instead of screws, and the identities
    of the Adams-style acceleration. Exit status 1 if any check fails."""
    with errors_to_status():
        check_intervals(intervals)
        _check_output(output, linkage, motion)
        from .analysis import load
        from .report import checks
        from .report.progress import progress_for
        from .verify.check import DEFAULT_SAMPLES, verify

        model, motion = load(linkage, motion, dict(given_values(given)))
        progress = progress_for(f"{model.name}: following the motion", quiet)
        try:
            verification = verify(model, motion, intervals=intervals,
                                  samples=samples or DEFAULT_SAMPLES, progress=progress,
                                  branch=parse_branch(branch))
        finally:
            if progress is not None:
                progress.close()
        writers = {"json": lambda handle: handle.write(checks.to_json(verification)),
                   "csv": lambda handle: handle.write(checks.to_csv(verification)),
                   "table": lambda handle: checks.render(verification, file=handle)}
        _write(output, writers[fmt])
        if not verification.passed:
            names = ", ".join(c.name for c in verification.failed)
            click.echo(f"kinacc: check failed: {names}", err=True)
            raise SystemExit(1)


EPILOG_RECONCILE = """\b
Examples:
  kinacc reconcile four-bar four_bar.csv
  kinacc reconcile fanuc adams.csv --unit deg --column 1-2=JOINT_2 --column 2-3=JOINT_3
  kinacc reconcile fanuc adams.csv --time TIME --format csv -o relative.csv
  kinacc reconcile four-bar export.csv --branch 1 -q
"""


def _column_option(ctx, param, values):
    mapping = {}
    for value in values:
        pair, sep, header = value.partition("=")
        if not sep or not pair.strip() or not header.strip():
            raise click.BadParameter(f"'{value}': expected PAIR=HEADER, e.g. 1-2=JOINT_2")
        mapping[header.strip()] = pair.strip()
    return mapping


@main.command(epilog=EPILOG_RECONCILE)
@click.argument("linkage", metavar="NAME|FILE")
@click.argument("export", metavar="EXPORT.csv")
@motion_option
@set_option
@click.option("--column", "columns", multiple=True, metavar="PAIR=HEADER", callback=_column_option,
              help="Compare the column named HEADER with pair PAIR (repeatable). Columns named "
                   "as pairs need none.")
@click.option("--unit", type=click.Choice(("rad", "deg")), default=None,
              help="Unit of the accelerations (rad/s² or deg/s²) for columns whose header does "
                   "not say it, e.g. '1-2 [deg/s^2]'. Default rad.")
@click.option("--time", "time_column", metavar="NAME",
              help="The time column (s). Default: the column named t or time.")
@click.option("--slack", type=click.FloatRange(min=0), default=None, metavar="K",
              help="Allowance for the program's own error, in units of the last printed digit, "
                   "beyond the rounding's half unit (default 0.5).")
@click.option("--format", "fmt", type=click.Choice(("table", "csv")), default="table",
              show_default=True, help="table for people; csv writes the relative values.")
@click.option("--intervals", type=click.IntRange(min=1), metavar="N",
              help="Override the number of time intervals of the motion's grid.")
@output_option
@branch_option
@quiet_option
def reconcile(linkage, export, motion, given, columns, unit, time_column, slack, fmt, intervals, output,
              branch, quiet):
    """Say what each column of a CSV of joint angular accelerations (or velocities) exported
    from a multibody program (Adams, SolidWorks Motion) is — the relative α, −α, |α| or the
    Adams-style |α#| — and print the relative values at the same instants. Columns that name
    no pair are skipped with a note. Exit status 1 if a compared column matches nothing or a
    pair's exported velocity and acceleration contradict each other."""
    with errors_to_status():
        check_intervals(intervals)
        from .report.reconciliation import run
        from .verify.reconcile import DEFAULT_SLACK

        status = run(linkage, export, columns, unit, time_column,
                     DEFAULT_SLACK if slack is None else slack, fmt, intervals, output,
                     parse_branch(branch), quiet, motion, dict(given_values(given)))
        if status:
            raise SystemExit(status)


EPILOG_DRAW = """\b
Examples:
  kinacc draw fanuc --at 0 -o fanuc.png
  kinacc draw four-bar --animate four-bar.gif
  kinacc draw my-arm.yaml --at 1.5 --frames -o arm.svg
"""


@main.command(epilog=EPILOG_DRAW)
@click.argument("linkage", metavar="NAME|FILE")
@click.option("--at", "at", type=InstantType(), default=None, metavar="T",
              help="The instant drawn (s; a number or an expression such as pi/3); default: "
                   "the start of the motion.")
@click.option("--output", "-o", "output", metavar="PATH", default=None,
              help="Write the drawing at --at to PATH (.png, .svg or .pdf).")
@click.option("--animate", metavar="PATH.gif", default=None,
              help="Write an animation over the whole motion to PATH.gif.")
@click.option("--steps", type=click.IntRange(min=2, max=2000), default=60, show_default=True,
              metavar="N", help="Frames of the animation, spread evenly over the motion.")
@click.option("--frames", is_flag=True, help="Also draw every link frame's x/y/z axes.")
@branch_option
@motion_option
@set_option
def draw(linkage, motion, given, at, output, animate, steps, frames, branch):
    """A picture of the linkage: links as segments between the pair axes, pair axes as labelled
    arrows, from forward kinematics of the solved configuration (a mistyped DH row or pair
    point shows at once). With --animate, a GIF over the motion."""
    with errors_to_status():
        from .analysis import load
        from .input.catalog import resolve
        from .input.values import within_range
        from .report.atomic import check_distinct
        from .report.drawing import draw as draw_linkage

        check_distinct({"--output": output, "--animate": animate},
                       {"the linkage file": resolve(linkage), "the motion file": motion})
        model, motion = load(linkage, motion, dict(given_values(given)))
        if at is not None:
            at = _in_file(lambda: within_range(at, motion.grid), model.source)
        draw_linkage(model, motion, at=at, output=output, animate=animate, steps=steps,
                     frames=frames, branch=parse_branch(branch))


EPILOG_BRANCHES = """\b
Examples:
  kinacc branches fanuc --at 0
  kinacc branches four-bar --format json
  kinacc branches puma560 --format csv --output solutions.csv
  kinacc compare four-bar --branch 1
  kinacc solve puma560 --branch front/up/no-flip --at 1
"""


@main.command(epilog=EPILOG_BRANCHES)
@click.argument("linkage", metavar="NAME|FILE")
@motion_option
@set_option
@click.option("--at", "at", type=InstantType(), default=None, metavar="T",
              help="The instant (s; a number or an expression such as pi/3); default: the "
                   "start of the motion.")
@output_options()
def branches(linkage, motion, given, at, fmt, output, quiet):
    """Every solution of the position equations at an instant; the followed one is marked."""
    with errors_to_status():
        _check_output(output, linkage, motion)
        from .analysis import branches as branch_listing
        from .analysis import load
        from .input.values import within_range

        model, motion = load(linkage, motion, dict(given_values(given)))
        if at is not None:
            at = _in_file(lambda: within_range(at, motion.grid), model.source)
        listing = branch_listing(model, motion, at=at)
        if fmt == "json":
            import json

            _write(output, lambda handle: handle.write(json.dumps(listing, indent=2) + "\n"))
        elif fmt == "csv":
            from .report.export import branches_csv

            _write(output, lambda handle: handle.write(branches_csv(listing)))
        else:
            from .report.table import branch_table, render

            _write(output, lambda handle: render([branch_table(listing)], file=handle))


EPILOG_EXPORT_DH = """\b
Examples:
  kinacc export-dh arm.urdf
  kinacc export-dh ur5_robot.urdf --tip tool0 --convention distal > ur5-dh.yaml
  kinacc export-dh fanuc --convention distal
"""


@main.command("export-dh", epilog=EPILOG_EXPORT_DH)
@click.argument("source", metavar="FILE.urdf|NAME|FILE")
@click.option("--convention", type=click.Choice(("proximal", "distal")), default="proximal",
              show_default=True, help="proximal (Craig, modified) or distal (classic) DH.")
@click.option("--base", "base", metavar="LINK", help="URDF: the first link of the chain "
              "(default: the root link).")
@click.option("--tip", "tip", metavar="LINK", help="URDF: the last link of the chain (default: "
              "the end of the tree, if it does not branch).")
def export_dh(source, convention, base, tip):
    """Print the Denavit-Hartenberg table of a serial chain (a URDF's, or a linkage file's) as
    a linkage file in the dh: form, with the base and tool frames it needs."""
    with errors_to_status():
        from .derive.dh import dh_table
        from .input.catalog import is_urdf
        from .input.urdf_form import urdf_linkage
        from .report.dh import to_yaml

        if is_urdf(source):
            linkage = urdf_linkage(source, base, tip)
        else:
            if base is not None or tip is not None:
                raise click.UsageError("--base and --tip choose the chain of a URDF; "
                                       f"{source} is a linkage file")
            from .analysis import load

            linkage = load(source)[0]
        sys.stdout.write(to_yaml(dh_table(linkage, convention), linkage, os.path.basename(source)))


@main.command(epilog=EPILOG_EXAMPLES)
@click.argument("name", metavar="[NAME]", required=False)
@click.option("--show", is_flag=True,
              help="Print the example's file, to copy and start from (needs NAME).")
def examples(name, show):
    """List the shipped linkages (use the NAME with solve or compare). With NAME, that
    example's description and file; with --show, the file itself, to copy."""
    with errors_to_status():
        from .input.catalog import describe, example, shipped

        if name is None:
            if show:
                raise click.UsageError("--show needs the NAME of an example, e.g. "
                                       "'kinacc examples fanuc --show'")
            for path in shipped().values():
                click.echo(describe(path))
            return
        path = example(name)
        if show:
            with open(path, "rb") as handle:
                sys.stdout.buffer.write(handle.read())
            return
        click.echo(describe(path))
        click.echo(f"file: {path}")
        click.echo(f"start from a copy: kinacc examples {name} --show > my-linkage.yaml")


def _in_file(function, path):
    """``function()``; an input error without a file (``--at`` outside ``motion.time``)
    names the linkage file."""
    from .core.errors import InputError

    try:
        return function()
    except InputError as error:
        error.file = error.file or path
        raise


EPILOG_DESCRIBE = """\b
Examples:
  kinacc describe planar-four-bar
  kinacc describe planar-four-bar --set crank=50
  kinacc describe my-arm.yaml
"""


@main.command(epilog=EPILOG_DESCRIBE)
@click.argument("linkage", metavar="NAME|FILE")
@set_option
def describe(linkage, given):
    """What a linkage file means: its parameters, the values derived from them, and each link's
    lengths and twists between its axes and the offsets along them."""
    with errors_to_status():
        from .input.catalog import linkage_file
        from .report.description import describe_lines

        path = linkage_file(linkage, "describe")
        for line in describe_lines(path, dict(given_values(given))):
            click.echo(line)


EPILOG_SWEEP = """\b
Examples:
  kinacc sweep planar-four-bar --vary crank=30:50:5
  kinacc sweep planar-four-bar --vary crank=30:50:5 --vary coupler=110,120,130 --format csv
  kinacc sweep planar-four-bar --vary crank=38:42 --samples 1000 --seed 7 --workers 2
  kinacc sweep six-bar --vary arm=40mm:60mm:5mm --metric velocity --format json
  kinacc sweep planar-four-bar --vary ground=100:200:20 --dask tcp://127.0.0.1:8786
"""


@main.command(epilog=EPILOG_SWEEP)
@click.argument("linkage", metavar="NAME|FILE")
@click.option("--vary", "vary", multiple=True, metavar="NAME=SPEC",
              help="Vary parameter NAME over LOW:HIGH:STEP (HIGH included) or V1,V2,… (values "
                   "may carry a unit: 30mm); repeatable: the grid of all combinations.")
@click.option("--samples", type=click.IntRange(min=1), default=None, metavar="N",
              help="Instead of the grid, N random variants: each NAME uniform in LOW:HIGH (or "
                   "one of its values), seeded.")
@click.option("--seed", type=int, default=0, show_default=True, metavar="N",
              help="Seed of the --samples draws (the same seed, the same variants).")
@set_option
@click.option("--metric", "metrics", multiple=True, metavar="velocity|point=SPEC",
              help="Also per variant: 'velocity', the peak |ω| of each pair; 'point=SPEC', the "
                   "peak |a| of a point named as solve --points does (e.g. point=Ocoupler). "
                   "Repeatable; CSV and JSON.")
@click.option("--intervals", type=click.IntRange(min=1), metavar="N",
              help="Override the number of time intervals of the motion's grid.")
@click.option("--workers", type=int, default=None, metavar="N",
              help="Run the variants in N local processes (default: all cores).")
@click.option("--dask", metavar="ADDRESS",
              help="Run the variants on the Dask scheduler at ADDRESS (tcp://host:8786) "
                   "instead; needs pip install 'kinacc[dask]'.")
@click.option("--format", "fmt", type=click.Choice(FORMATS), default="table",
              show_default=True, help="table for people; json or csv (one row per variant).")
@click.option("--output", "-o", "output", metavar="PATH", default=None,
              help="Write the table, JSON or CSV to PATH instead of stdout; the file is "
                   "replaced only when complete.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar on stderr (for scripts).")
def sweep(linkage, vary, samples, seed, given, metrics, intervals, workers, dask, fmt, output,
          quiet):
    """A design study: one analysis per variant of the file's parameters, one row per variant
    (the values, ok / cannot assemble at t / singular at t, per pair the peak |α| and the
    largest |α#| − |α| with their instants). A failed variant is a row; the study goes on."""
    with errors_to_status():
        from .report.sweep import SweepRequest
        from .report.sweep import sweep as run_sweep

        run_sweep(SweepRequest(linkage=linkage, vary=tuple(vary), given=given_values(given),
                               samples=samples, seed=seed, metrics=tuple(metrics),
                               intervals=intervals, workers=workers, dask=dask, fmt=fmt,
                               output=output, quiet=quiet))


class errors_to_status:
    """Context manager: a kinacc error becomes ``kinacc: error: …`` on stderr and its status.

    Inside it numpy's floating-point warnings ("overflow encountered in dot") are silenced:
    they would print two lines of library source on stderr, and the analysis checks its
    residuals, condition numbers and results itself (absurd numbers in a file end as one
    error line, exit 1).
    """

    def __enter__(self):
        import warnings

        self._warnings = warnings.catch_warnings()
        self._warnings.__enter__()
        warnings.filterwarnings("ignore", message=".* encountered in ", category=RuntimeWarning)
        return self

    def __exit__(self, kind, error, traceback):
        self._warnings.__exit__(None, None, None)
        from .core.errors import KinaccError, describe_os_error

        if error is None:
            try:  # a full stdout (> /dev/full) fails here, not at the interpreter's exit
                sys.stdout.flush()
            except OSError as failed:
                error = failed
        if error is None or isinstance(error, (click.exceptions.Exit, click.ClickException,
                                               click.exceptions.Abort, SystemExit, Interrupted)):
            return False
        if isinstance(error, KeyboardInterrupt):
            _interrupted(error)
        if isinstance(error, KinaccError):
            click.echo(f"kinacc: error: {printable(error.message)}", err=True)
            raise SystemExit(error.exit_status)
        if isinstance(error, BrokenPipeError):
            _discard_stdout()
            raise SystemExit(0)
        import errno

        if isinstance(error, OSError) and error.errno in {getattr(errno, name, None)
                                                          for name in _OUTPUT_ERRNOS}:
            _discard_stdout()
            click.echo(f"kinacc: error: cannot write the output: {describe_os_error(error)}",
                       err=True)
            raise SystemExit(1)
        if type(error).__name__ == "LinAlgError":  # numpy's, on non-finite numbers
            click.echo(f"kinacc: error: numerical failure ({error}): non-finite numbers in the "
                       "equations — are the linkage's dimensions and the motion sensible?",
                       err=True)
            raise SystemExit(1)
        if os.environ.get("KINACC_DEBUG"):
            return False
        click.echo(f"kinacc: internal error: {kind.__name__}: {printable(str(error))} — please "
                   "report it (set KINACC_DEBUG=1 for the traceback)", err=True)
        raise SystemExit(1)


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's final flush of what could not be
    written does not fail a second time (Python's documented recipe for SIGPIPE)."""
    try:
        descriptor = os.open(os.devnull, os.O_WRONLY)
        os.dup2(descriptor, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # CliRunner's stdout has no descriptor
        pass


def printable(message: str) -> str:
    """``message`` on one line, at most :data:`~kinacc.core.errors.MAX_MESSAGE` characters:
    control and format characters (a newline in a key read from a file, an escape sequence, a
    bidirectional override) and lone surrogates are shown as escapes, not sent to the
    terminal."""
    import unicodedata

    from .core.errors import bounded

    return bounded("".join(ch.encode("unicode_escape").decode("ascii")
                           if unicodedata.category(ch) in ("Cc", "Cs", "Cf") else ch
                           for ch in message))


if __name__ == "__main__":  # pragma: no cover
    main()
