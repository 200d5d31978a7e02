"""Command-line interface: a thin layer over the library (parse, call, format).

Every user error ends in one line on stderr, ``rollsweep: error: ...``, naming
the option at fault, and exit code 2; a case that does not converge is not a
user error: it is reported with its reason and exit code 1.
"""
from __future__ import annotations

import io
import json
import logging
import math
import os
import sys

import click
import numpy as np

from . import __version__
from .errors import InputError, RollsweepError
from .logs import log_to_stderr
from .model import (
    PULLOFF,
    V0_from_speed,
    check_held_speed,
    check_k,
    check_load,
    check_tabor,
    check_V0,
    validate_problem,
)
from .timelimit import time_limit

#: how ``rollsweep solve`` spells the solver settings in its errors.
SETTING_OPTIONS = {"tol": "--tol", "atol": "--atol", "N": "--N", "L": "--L"}


class OneLineErrors(click.Group):
    """A click Group whose usage errors are printed as a single line."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            rv = super().main(*args, **kwargs)
        except click.exceptions.Exit as exc:
            sys.exit(exc.exit_code)
        except (click.exceptions.Abort, KeyboardInterrupt):
            click.echo("rollsweep: interrupted", err=True)
            sys.exit(130)
        except click.ClickException as exc:
            click.echo(f"rollsweep: error: {_one_line(exc)}", err=True)
            sys.exit(exc.exit_code)
        except RollsweepError as exc:  # bad input, or an archive that cannot be used as asked
            click.echo(f"rollsweep: error: {exc}", err=True)
            sys.exit(2)
        except OSError as exc:  # the file system refused (read-only, full, vanished): not a bug
            where = f"{exc.filename}: " if exc.filename else ""
            click.echo(f"rollsweep: error: {where}{exc.strerror or exc}", err=True)
            sys.exit(2)
        sys.exit(rv if isinstance(rv, int) else 0)


class OutputPath(click.Path):
    """A file this command will write, checked before any work starts.

    It must not be a directory, and the directory it goes in must be one and
    be writable; with ``make_parents`` a missing directory is allowed if it can
    be created there (it is created when the file is written).
    """

    def __init__(self, make_parents=False, allow_dash=False):
        super().__init__(dir_okay=False, allow_dash=allow_dash)
        self.make_parents = make_parents

    def convert(self, value, param, ctx):
        value = super().convert(value, param, ctx)
        if value == "-" and self.allow_dash:
            return value
        path = os.path.abspath(os.fspath(value))
        if os.path.isdir(path):
            self.fail(f"{value} is a directory", param, ctx)
        parent = os.path.dirname(path)
        existing = parent
        while not os.path.exists(existing):
            existing = os.path.dirname(existing)
        if existing != parent and not self.make_parents:
            self.fail(f"{value}: no directory {os.path.dirname(os.fspath(value)) or '.'}", param, ctx)
        if not os.path.isdir(existing):
            self.fail(f"{value}: {existing} is not a directory", param, ctx)
        if not _can_create_in(existing):
            self.fail(f"{value}: cannot write in {existing}", param, ctx)
        return value


def _can_create_in(directory):
    """True if a file can be created in ``directory``: tried, since os.access says yes to root everywhere.

    (A read-only file system, /proc, or a directory of another user all fail
    here, before the work, rather than when the result is written.)
    """
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".rollsweep-probe-"):
            return True
    except OSError:
        return False


def _one_line(exc):
    """A click error in the house style of every rollsweep error: ``WHERE: what is wrong``.

    WHERE is the option or argument at fault, as the user typed it (the
    spelling :class:`~rollsweep.errors.InputError` uses for an option or a
    YAML key); usage errors add where to read the help.
    """
    where, what = _where_and_what(exc)
    message = f"{where}: {what}" if where else what
    if isinstance(exc, click.UsageError) and exc.ctx is not None and "--help" not in message:
        message = f"{message} (see '{exc.ctx.command_path} --help')"
    return " ".join(message.split())


def _where_and_what(exc):
    if isinstance(exc, click.MissingParameter):
        kind = exc.param_type or (exc.param.param_type_name if exc.param is not None else "parameter")
        extra = exc.param.type.get_missing_message(param=exc.param, ctx=exc.ctx) if exc.param is not None else None
        detail = "; ".join(_sentence(m) for m in (exc.message, extra) if m)
        return _param_hint(exc), f"missing {kind}" + (f": {detail}" if detail else "")
    if isinstance(exc, click.BadParameter):
        return _param_hint(exc), _sentence(exc.message)
    if isinstance(exc, click.NoSuchOption):
        maybe = f" (did you mean {' or '.join(exc.possibilities)}?)" if exc.possibilities else ""
        return exc.option_name, f"no such option{maybe}"
    if isinstance(exc, click.BadOptionUsage):
        return exc.option_name, _sentence(exc.message)
    return None, _sentence(exc.format_message())


def _param_hint(exc):
    """The option or argument an error is about, unquoted ('--jobs / -j' for one with two names)."""
    hint = exc.param_hint
    if hint is None and exc.param is not None:
        hint = exc.param.get_error_hint(exc.ctx)
    if hint is None:
        return None
    joined = hint if isinstance(hint, str) else " / ".join(hint)
    return " / ".join(h.strip("'\"") for h in joined.split(" / "))


def _sentence(text):
    """Click's messages end with a full stop and some start capitalised; rollsweep's do neither."""
    text = str(text).strip().rstrip(".")
    return text[:1].lower() + text[1:] if text[:2].istitle() and not text[:2].isupper() else text


def _all_finite(values, name):
    for value in values:
        if not math.isfinite(value):
            raise click.BadParameter(f"must be finite, got {value}", param_hint=name)
    return values


def _finite(name):
    def check(ctx, param, value):
        if value is not None and not math.isfinite(value):
            raise click.BadParameter(f"must be finite, got {value}", param_hint=name)
        return value
    return check


@click.group(cls=OneLineErrors, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rollsweep")
@click.option("-v", "--verbose", count=True,
              help="Log the solver's progress to stderr: -v the route of each case (stalls, rounds of a pull-off "
                   "search, Richardson levels), -vv also debug detail.")
def main(verbose):
    """Rolling friction of a rigid cylinder on or under an adhesive viscoelastic half-plane."""
    if verbose:
        log_to_stderr(logging.INFO if verbose == 1 else logging.DEBUG)


#: the wall-clock limit of one case (rollsweep.timelimit); past it the case is reported as failed
TIME_LIMIT_OPTION = click.option(
    "--time-limit", "seconds", type=click.FloatRange(min=0, min_open=True), default=None, metavar="SECONDS",
    help="Stop a case after this many seconds of wall-clock time and report it as failed, with that reason "
         "(run: each case, and run --retry-failed with a larger limit tries them again; incline: each angle "
         "and side).")


@main.command("solve")
@click.option("--lam", type=float, default=None, callback=_finite("--lam"),
              help="Maugis-Tabor parameter lam > 0.")
@click.option("--k", "k", type=float, default=None, callback=_finite("--k"),
              help="Modulus ratio E0/E_inf in (0, 1] (1 = elastic).")
@click.option("--W", "load", type=str, default=None,
              help="Dimensionless load W (> 0 on, < 0 under the plane), or 'pulloff'.")
@click.option("--V0", "V0", type=float, default=None, callback=_finite("--V0"),
              help="Dimensionless speed V0 = v tau / a0 > 0.")
@click.option("--V", "V", type=float, default=None, callback=_finite("--V"),
              help="Instead of --V0: the speed as V = v tau / beta > 0, held fixed (with --W pulloff, the pull-off "
                   "at a given speed; V0 is then found with the load).")
@click.option("--tol", type=float, default=1e-3, show_default=True, help="Relative accuracy asked of F_T*, in (0, 1).")
@click.option("--atol", type=float, default=1e-6, show_default=True,
              help="Absolute accuracy floor on F_T* (for F_T* near 0), > 0.")
@click.option("--N", "n_elements", type=int, default=None,
              help="Uniform mesh of N elements instead of automatic resolution (32 to 10000).")
@click.option("--L", "length", type=float, default=None, help="Domain length (default: chosen from lam, W and tol).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--fields", "fields_path", type=OutputPath(), default=None,
              help="Save X, P, U, H and element widths of the finest mesh to this .npz file.")
@click.option("--adhesion", type=click.Choice(["lj", "none"]), default="lj", show_default=True,
              help="'none': hard contact without adhesion (Hunter's problem; needs only --k and --V0).")
@click.option("--si", "si", is_flag=True,
              help="Give the case in SI units (--R --E0 --Einf --nu --tau --dgamma --sigma0 --w --v) "
                   "instead of lam, k, W, V0; results are reported in both.")
@click.option("--R", "R", type=float, default=None, help="[--si] cylinder radius, m.")
@click.option("--E0", "E0", type=float, default=None, help="[--si] relaxed Young's modulus, Pa.")
@click.option("--Einf", "Einf", type=float, default=None, help="[--si] instantaneous Young's modulus, Pa.")
@click.option("--nu", "nu", type=float, default=None, help="[--si] Poisson's ratio.")
@click.option("--tau", "tau", type=float, default=None, help="[--si] retardation time, s.")
@click.option("--dgamma", "dgamma", type=float, default=None, help="[--si] work of adhesion, J/m^2.")
@click.option("--sigma0", "sigma0", type=float, default=None, help="[--si] peak LJ cohesive stress, Pa.")
@click.option("--w", "w", type=str, default=None,
              help="[--si] load per unit length, N/m (> 0 on, < 0 under the plane), or 'pulloff'.")
@click.option("--v", "v", type=float, default=None, help="[--si] rolling speed, m/s.")
@click.option("--low-speed-limit", "limit", is_flag=True,
              help="Instead of a speed: c = lim F_T*/V0 as V0 -> 0 and the exact alpha of eq. 21 (no --V0).")
@click.option("--asymptotic", is_flag=True,
              help="No BEM solve: the Persson-Brener estimate with the alpha of the converged large-lam BEM, for "
                   "lam beyond 100 (V0 <= 1, a load, not pull-off); its +- is the error measured against the BEM.")
@TIME_LIMIT_OPTION
def solve_command(lam, k, load, V0, V, tol, atol, n_elements, length, as_json, fields_path, adhesion, si, R, E0,
                  Einf, nu, tau, dgamma, sigma0, w, v, limit, asymptotic, seconds):
    """Solve one steady rolling case.

    Example: rollsweep solve --lam 3 --k 0.001 --W 0.1 --V0 1
    """
    from .science.physical import results_in_si
    from .solvers import SolverSettings, get_method

    if adhesion == "none":
        if limit:
            raise click.BadParameter("not with --adhesion none (the limit is of the adhesive friction)",
                                     param_hint="--low-speed-limit")
        _refuse(((V, "--V"),), "not used with --adhesion none (give --V0)")
        with time_limit(seconds):
            return _solve_adhesionless(lam, k, load, V0, tol, atol, n_elements, length, as_json, fields_path)
    if limit:
        if asymptotic:
            raise click.BadParameter("not with --asymptotic (the limit is a BEM solve)", param_hint="--low-speed-limit")
        _refuse(((V, "--V"),), "not used with --low-speed-limit (the limit V0 -> 0 of the dimensionless case)")
        with time_limit(seconds):
            return _low_speed_limit(lam, k, load, V0, tol, atol, n_elements, length, as_json, fields_path, si)
    settings = SolverSettings(tol=tol, atol=atol, N=n_elements, L=length, names=SETTING_OPTIONS)
    if asymptotic:
        _refuse(((n_elements, "--N"), (length, "--L"), (fields_path, "--fields")),
                "not with --asymptotic (no mesh, no fields: it is a closed-form estimate)")

    system = None
    if si:
        system, values = _si_case(lam, k, load, V0, V, R, E0, Einf, nu, tau, dgamma, sigma0, w, v)
    elif any(x is not None for x in (R, E0, Einf, nu, tau, dgamma, sigma0, w, v)):
        raise click.UsageError("the SI options (--R, --E0, ..., --w, --v) need --si")
    else:
        values = _dimensionless_case(lam, k, load, V0, V, bem=not asymptotic)
    if asymptotic:
        return _asymptotic(values, as_json, system)
    with time_limit(seconds):
        result = get_method("rolling").solve(values, settings, fields=fields_path is not None)
    if fields_path is not None and result.converged:
        _write_npz(fields_path, result)
    if as_json:
        data = result.to_json_dict()
        if system is not None:
            data["si"] = results_in_si(system, result)
        click.echo(json.dumps(data))
    else:
        click.echo(result.summary())
        if system is not None and result.converged:
            si = results_in_si(system, result)
            click.echo(f"SI: w = {si['w']:.6g} N/m, v = {si['v']:.6g} m/s, f_T = {si['f_T']:.6g} N/m, "
                       f"mu = f_T/|w| = {si['mu']:.6g}, contact (tensile peaks) {si['contact_width']:.6g} m, "
                       f"a0 = {si['a0']:.6g} m, beta = {si['beta']:.6g} m")
    return 0 if result.converged else 1


def _dimensionless_case(lam, k, load, V0, V, bem=True):
    """The rolling method's parameters from --lam, --k, --W and one of --V0 and --V, checked (lam within the
    BEM's range when ``bem``)."""
    _require(((lam, "--lam"), (k, "--k"), (load, "--W")))
    if V0 is not None and V is not None:
        raise click.BadParameter("give the speed as --V0 or as --V, not both", param_hint="--V")
    if V0 is None and V is None:
        raise click.MissingParameter(param_hint=["--V0", "--V"], param_type="option", message="give one speed")
    values = {"lam": check_tabor(lam, "--lam", bem=bem), "k": check_k(k, "--k"), "W": check_load(load, "--W")}
    if V is None:
        return {**values, "V0": check_V0(V0, "--V0")}
    return {**values, "V": check_held_speed(V, "--V")}


def _asymptotic(values, as_json, system):
    """``solve --asymptotic``: the Persson-Brener estimate (:mod:`rollsweep.science.asymptotic`)."""
    from .science.asymptotic import persson_brener_estimate
    from .science.physical import results_per_length

    names = ("--lam", "--k", "--W", "--V0") if system is None else ("--sigma0", "--Einf", "--w", "--v")
    load, V0 = values["W"], values.get("V0")
    if V0 is None and load != PULLOFF:  # --V at a load
        V0 = V0_from_speed(values["V"], load)
    result = persson_brener_estimate(values["lam"], values["k"], load, V0, names=names)
    si = None
    if system is not None:   # as solve --si reports it, but with no contact width (no pressure field)
        si = {"lam": system.tabor, "k": system.k, "f_T_error": float(system.friction_force(result.error_estimate,
                                                                                          result.W))}
        per_length = results_per_length(system, result.W, result.V0, result.FT_star, math.nan)
        si.update({name: float(value) for name, value in per_length.items() if name != "contact_width"})
    if as_json:
        data = result.to_json_dict()
        if si is not None:
            data["si"] = si
        click.echo(json.dumps(data))
    else:
        click.echo(result.summary())
        if si is not None:
            click.echo(f"SI: w = {si['w']:.6g} N/m, v = {si['v']:.6g} m/s, f_T = {si['f_T']:.6g} +- "
                       f"{si['f_T_error']:.2g} N/m")
    return 0


def _si_case(lam, k, load, V0, V, R, E0, Einf, nu, tau, dgamma, sigma0, w, v):
    """(system, the rolling method's parameters) from the SI options of ``solve --si``
    (:func:`rollsweep.science.physical.dimensionless_case`: a pull-off holds the speed v)."""
    from .science.physical import dimensionless_case

    _refuse(((lam, "--lam"), (k, "--k"), (load, "--W"), (V0, "--V0"), (V, "--V")),
            "give the case either in SI units (--si) or dimensionless, not both")
    values = {"--R": R, "--E0": E0, "--Einf": Einf, "--nu": nu, "--tau": tau, "--dgamma": dgamma,
              "--sigma0": sigma0, "--w": w, "--v": v}
    missing = [name for name, value in values.items() if value is None]
    if missing:
        raise click.UsageError(f"--si needs {', '.join(missing)}")
    system = _physical_system(dict(R=R, E0=E0, Einf=Einf, nu=nu, tau=tau, dgamma=dgamma, sigma0=sigma0))
    return system, dimensionless_case(system, w, v, where=("--w", "--v"))


@main.command()
@click.argument("spec_file", metavar="SPEC", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=OutputPath(make_parents=True), default=None,
              help="Archive to write (default: the spec's output, else results/<name>.h5).")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=None,
              help="Worker processes (default: all cores).")
@click.option("--executor", type=click.Choice(["process", "dask", "mpi"]), default="process", show_default=True,
              help="Where the cases run: local processes, a Dask cluster, or MPI ranks.")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="Dask scheduler to connect to (default: a LocalCluster of --jobs workers).")
@click.option("--shard", metavar="I/N", default=None,
              help="Run only shard I of N (0 <= I < N) into its own archive; combine with 'rollsweep merge'.")
@click.option("--retry-failed", is_flag=True, help="Also run again the cases archived as failed.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: when stderr is a terminal).")
@TIME_LIMIT_OPTION
def run(spec_file, output, jobs, executor, scheduler, shard, retry_failed, progress, seconds):
    """Run the sweep of a YAML spec into an HDF5 archive (resumes an existing one).

    Example: rollsweep run configs/quick.yaml -j 2
    """
    from .sweeps.driver import parse_shard, run_sweep
    from .sweeps.spec import load_spec

    spec = load_spec(spec_file)
    shard_ = parse_shard(shard) if shard is not None else None
    if scheduler is not None and executor != "dask":
        raise click.BadParameter("only with --executor dask", param_hint="--scheduler")
    if progress is None:
        progress = sys.stderr.isatty()
    report = run_sweep(spec, output, executor, jobs, shard_, retry_failed, progress, scheduler,
                       command=" ".join(sys.argv), time_limit=seconds)
    click.echo(_format_report(report))
    if not report.ran and report.not_ok and not report.interrupted:
        n = report.not_ok
        click.echo(f"nothing to run: {n} case{'s' * (n != 1)} of the spec {'are' if n != 1 else 'is'} archived "
                   f"as failed (--retry-failed runs {'them' if n != 1 else 'it'} again)", err=True)
    if report.missed:
        click.echo(f"accuracy: {len(report.missed)} of the {report.ok} ok cases missed the tolerance "
                   f"(rollsweep info {report.output} lists them)", err=True)
    for key, reason in report.failures[:5]:
        click.echo(f"failed: {key}: {reason}", err=True)
    if len(report.failures) > 5:
        click.echo(f"failed: ... and {len(report.failures) - 5} more (rollsweep info {report.output})", err=True)
    if report.error:
        click.echo(f"rollsweep: error: {report.error}", err=True)
    elif report.interrupted:
        click.echo("interrupted: finished cases are archived; run the same command again to resume", err=True)
    return report.exit_code


def _format_report(r):
    where = f" on {r.workers} {r.executor} worker{'s' * (r.workers != 1)}" if r.ran else ""
    return (f"{r.name}: {r.total} cases; {r.archived} already archived, {r.ran} run ({r.ok} ok, {r.failed} failed)"
            f"{where} in {r.seconds:.1f} s -> {r.output}")


@main.command()
@click.argument("archive_path", metavar="ARCHIVE", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--spec", "show_spec", is_flag=True, help="Print the spec text of the last run.")
def info(archive_path, as_json, show_spec):
    """Spec, counts by status, parameter ranges and timings of an archive."""
    from .sweeps.archive import header
    from .sweeps.reports import format_summary, summarize

    if show_spec:
        click.echo(header(archive_path)["spec"], nl=False)
        return 0
    summary = summarize(archive_path)
    click.echo(json.dumps(summary, indent=1) if as_json else format_summary(summary))
    return 0


@main.command()
@click.argument("archive_path", metavar="ARCHIVE", type=click.Path(dir_okay=False))
@click.option("--csv", "csv_path", required=True, type=OutputPath(allow_dash=True),
              help="CSV file to write, - for standard output.")
def export(archive_path, csv_path):
    """One row per case: lam, k, W, V0, status, then every scalar result by its JSON name."""
    from .sweeps.reports import write_csv

    if csv_path == "-":
        write_csv(archive_path, sys.stdout)
        return 0
    buffer = io.StringIO()
    write_csv(archive_path, buffer)
    _write_atomically(csv_path, buffer.getvalue().encode())
    return 0


@main.command()
@click.argument("output", type=OutputPath(make_parents=True))
@click.argument("parts", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--overwrite", is_flag=True, help="Replace OUTPUT if it exists (once the new merge is complete).")
def merge(output, parts, overwrite):
    """Combine the shard archives PARTS of one spec into the new archive OUTPUT.

    Exit code 1 if cases of the spec are in no part or a part file does not
    exist (the merged archive is written all the same, from the parts there are).
    """
    from .sweeps.merge import merge_archives

    report = merge_archives(output, parts, overwrite=overwrite)
    for part in report.absent_parts:
        click.echo(f"missing part: {part} does not exist (its task did not write it: resubmit that shard)",
                   err=True)
    for part, status in report.unfinished_parts:
        click.echo(f"unfinished part: {part} (its last run is {status}: resubmit that shard to resume it)",
                   err=True)
    click.echo(f"merged {report.cases} cases from {report.parts} part{'s' * (report.parts != 1)} into {report.output}; "
               f"{len(report.duplicates)} duplicates, {len(report.missing)} missing")
    for key, first, second in report.duplicates[:5]:
        click.echo(f"duplicate: {key} in {first} and {second}", err=True)
    for key in report.missing[:5]:
        click.echo(f"missing: {key}", err=True)
    if len(report.missing) > 5:
        click.echo(f"missing: ... and {len(report.missing) - 5} more", err=True)
    return 1 if report.missing or report.absent_parts else 0


@main.command("fit-alpha")
@click.argument("archive_path", metavar="ARCHIVE", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list, one object per (lam, k, W) group.")
@click.option("--store/--no-store", default=True, show_default=True,
              help="Keep the table in the archive as /analysis/alpha.")
@click.option("--exact/--no-exact", default=True, show_default=True,
              help="Also the exact alpha of eq. 21 from each group's low-speed limit (one relaxed solve a group).")
def fit_alpha(archive_path, as_json, store, exact):
    """The Persson-Brener prefactor alpha for every (lam, k, W) group of a sweep (eqs. 21, 22, 17)."""
    from .errors import ArchiveBusy
    from .science.fits import fit_archive, format_fits

    try:
        fits = fit_archive(archive_path, store=store, exact=exact)
    except ArchiveBusy as exc:  # a sweep is writing it: storing must wait, reading need not
        raise ArchiveBusy(f"{str(exc).split(';')[0]}; storing the table must wait for it, "
                          "--no-store fits without writing") from None
    click.echo(json.dumps([f.as_dict() for f in fits]) if as_json else format_fits(fits))
    return 0


@main.group()
def theory():
    """Closed-form and semi-analytical theories (no BEM)."""


@theory.command("pb")
@click.option("--k", "k", type=click.FloatRange(min=0, max=1, min_open=True), required=True,
              help="E0/E_inf in (0, 1].")
@click.option("--u", "u", type=click.FloatRange(min=0, max=math.inf), multiple=True,
              callback=lambda ctx, param, value: _all_finite(value, "--u"), help="v/v0 (repeat for several speeds).")
@click.option("--u-logspace", nargs=3, type=float, default=None, metavar="E0 E1 N",
              help="N speeds u = 10^E0 ... 10^E1.")
@click.option("--s", "s", type=click.FloatRange(min=0, max=1, max_open=True), default=None,
              help="Power-law spectrum S(tau) ~ tau^-s on [tau1, tau2], 0 <= s < 1, instead of the "
                   "standard linear solid.")
@click.option("--tau1", type=click.FloatRange(min=0, min_open=True), default=1e-6, show_default=True,
              help="Shortest relaxation time of the power law (s).")
@click.option("--tau2", type=click.FloatRange(min=0, min_open=True), default=1.0, show_default=True,
              help="Longest relaxation time of the power law (s); u = 2 pi v tau2/c0.")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list of {u, G_trailing, fT}.")
def theory_pb(k, u, u_logspace, s, tau1, tau2, as_json):
    """Persson-Brener: G_trailing/Delta_gamma and f_T/Delta_gamma at v/v0 = u (paper eqs. 17, 27).

    Example: rollsweep theory pb --k 0.001 --u 0.01 --u 1
    """
    import numpy as np

    from .bem.materials import power_law_spectrum, sls_spectrum
    from .science import theory as pb

    speeds = list(u)
    if u_logspace is not None:
        e0, e1, n = _all_finite(u_logspace, "--u-logspace")
        if n < 1 or n != int(n):
            raise click.BadParameter(f"N must be an integer >= 1, got {n:g}", param_hint="--u-logspace")
        speeds += list(np.logspace(e0, e1, int(n)))
    if not speeds:
        raise click.UsageError("give at least one --u or --u-logspace")
    if s is not None and not tau1 < tau2:
        raise click.BadParameter(f"must be below --tau2 = {tau2:g}, got {tau1:g}", param_hint="--tau1")
    spectrum = sls_spectrum(k) if s is None else power_law_spectrum(k, s, tau1, tau2)
    y = np.atleast_1d(pb.trailing_release_rate(speeds, spectrum))
    rows = [{"u": float(v), "G_trailing": float(g), "fT": float(g - 1.0 / g)} for v, g in zip(speeds, y)]
    if as_json:
        click.echo(json.dumps(rows))
    else:
        click.echo(f"{'u':>12} {'G_trailing':>14} {'fT':>14}")
        for r in rows:
            click.echo(f"{r['u']:>12.6g} {r['G_trailing']:>14.8g} {r['fT']:>14.8g}")
    return 0


@main.command()
@click.argument("figure", metavar="FIGURE",
                type=click.Choice(["fig1b", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9",
                                  "alpha-lam"]))
@click.argument("archive_path", metavar="[ARCHIVE]", required=False, type=click.Path(dir_okay=False))
@click.option("-o", "--output", required=True, type=OutputPath(make_parents=True),
              help="Image file; the format follows the extension (.png, .pdf, .svg).")
def plot(figure, archive_path, output):
    """Draw a figure of the paper from a sweep archive (fig4 and fig9 are theory and need none).

    Example: rollsweep run configs/fig3.yaml && rollsweep plot fig3 results/fig3.h5 -o fig3.png
    """
    from .plotting.figures import THEORY_FIGURES, check_format, draw, save

    if figure in THEORY_FIGURES:
        if archive_path is not None:
            raise click.BadParameter(f"{figure} is drawn from theory alone; give no archive", param_hint="ARCHIVE")
    elif archive_path is None:
        raise click.MissingParameter(f"{figure} is drawn from a sweep archive (configs/{figure}.yaml)",
                                     param_hint="'ARCHIVE'", param_type="argument")
    check_format(output)  # before the figure is drawn
    drawing = draw(figure, archive_path)
    save(drawing.figure, output)
    for note in drawing.notes:
        click.echo(f"note: {note}", err=True)
    click.echo(f"{figure} -> {output}")
    return 0


#: the material and adhesion of a physical system, in SI units (``incline`` and ``incline-fit``).
SI_SYSTEM_OPTIONS = (("--R", "R", "cylinder radius, m"), ("--E0", "E0", "relaxed Young's modulus, Pa"),
                     ("--Einf", "Einf", "instantaneous Young's modulus, Pa"), ("--nu", "nu", "Poisson's ratio"),
                     ("--tau", "tau", "retardation time, s (tau2 of a power law)"),
                     ("--dgamma", "dgamma", "work of adhesion, J/m^2"),
                     ("--sigma0", "sigma0", "peak LJ cohesive stress, Pa"))


def _si_system_options(command):
    """The options of :data:`SI_SYSTEM_OPTIONS`, all required, plus --material, on ``command``."""
    command = click.option("--material", "material_file", type=click.Path(exists=True, dir_okay=False),
                           default=None, help="YAML file with a spec's material block (prony: or power_law:; "
                                              "times relative to --tau) instead of the standard linear solid.")(command)
    for flag, name, what in reversed(SI_SYSTEM_OPTIONS):
        command = click.option(flag, name, type=float, required=True, callback=_finite(flag), help=what)(command)
    return command


def _physical_system(values):
    """A PhysicalSystem from the SI options (errors name the option, ``--E0``)."""
    from .science.physical import PhysicalSystem

    try:
        return PhysicalSystem(**values)
    except InputError as exc:
        raise InputError(f"--{exc.where}", exc.message) from None


def _si_system(values, material_file):
    """(PhysicalSystem, Material or None) from the SI options and ``--material``."""
    from .bem.materials import material_from_settings
    from .sweeps.spec import load_material

    system = _physical_system(values)
    if material_file is None:
        return system, None
    return system, material_from_settings(load_material(material_file), system.k)


@main.command()
@click.option("--weight", type=float, required=True, callback=_finite("--weight"),
              help="Weight of the cylinder per unit length f, N/m.")
@click.option("--angle", "angles", type=float, multiple=True, callback=lambda c, p, v: _all_finite(v, "--angle"),
              help="Inclination theta in degrees, in (0, 90); repeat it for a sweep.")
@click.option("--angles", "angle_range", type=(float, float, int), default=None,
              help="A sweep of N angles spaced logarithmically from START to STOP degrees.", metavar="START STOP N")
@click.option("--under", is_flag=True, help="The cylinder hangs under the plane (w = -f cos theta).")
@click.option("--both", is_flag=True, help="Solve on and under the plane.")
@_si_system_options
@click.option("--tol", type=float, default=1e-3, show_default=True, help="Relative accuracy of each BEM solve.")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=1, show_default=True,
              help="Worker processes for a sweep of angles.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (a list for several cases).")
@click.option("--csv", "csv_path", type=OutputPath(), default=None, help="Write the results as a CSV table.")
@click.option("--asymptotic", is_flag=True,
              help="The Persson-Brener estimate with the large-lam alpha instead of BEM solves (for lam beyond "
                   "100; the stable root only, below V0 = 1).")
@click.option("--plot", "plot_path", type=OutputPath(make_parents=True), default=None,
              help="Draw v against theta (on and under the plane) to this image (.png, .pdf, .svg).")
@TIME_LIMIT_OPTION
def incline(weight, angles, angle_range, under, both, R, E0, Einf, nu, tau, dgamma, sigma0, material_file, tol, jobs,
            as_json, csv_path, asymptotic, plot_path, seconds):
    """The steady speed of a cylinder rolling down an incline (Barquins' experiment).

    The stable (low-speed) root of f_T(v) = f sin(theta) is returned, the
    unstable one reported; when f sin(theta) exceeds the peak friction the
    cylinder accelerates, and when f cos(theta) under the plane exceeds the
    pull-off force at rest it falls off (no steady rolling, exit 0 in both).

    Example: rollsweep incline --weight 2 --angle 2 --R 0.01 --E0 1e6 --Einf 1e9 --nu 0.5 --tau 0.01
    --dgamma 0.05 --sigma0 6e4
    """
    from .science.incline import incline_case, incline_sweep

    if under and both:
        raise click.BadParameter("give --under or --both, not both", param_hint="--both")
    angle_list = list(angles)
    if angle_range is not None:
        start, stop, n = angle_range
        if not (0 < start < 90 and 0 < stop < 90 and n >= 1):
            raise click.BadParameter("need 0 < START, STOP < 90 and N >= 1", param_hint="--angles")
        angle_list += [float(a) for a in np.geomspace(start, stop, n)]
    if not angle_list:
        raise click.MissingParameter("give --angle (repeatable) or --angles START STOP N", param_hint="--angle",
                                     param_type="option")
    if plot_path is not None:
        from .plotting.figures import check_format

        check_format(plot_path)
    system, material = _si_system(dict(R=R, E0=E0, Einf=Einf, nu=nu, tau=tau, dgamma=dgamma, sigma0=sigma0),
                                  material_file)
    for side in (False, True) if both else (under,):
        for a in angle_list:
            incline_case(system, weight, a, side, asymptotic=asymptotic)  # every input checked before any solve
    sides = ("on", "under") if both else (("under",) if under else ("on",))
    results = incline_sweep(system, weight, angle_list, sides, tol, material, jobs,
                            progress=sys.stderr.isatty() and len(angle_list) * len(sides) > 1, asymptotic=asymptotic,
                            time_limit=seconds)
    if as_json:
        rows = [r.to_json_dict() for r in results]
        click.echo(json.dumps(rows[0] if len(rows) == 1 else rows))
    else:
        click.echo("\n".join(r.summary() for r in results))
    if csv_path is not None:
        _write_atomically(csv_path, _incline_csv(results).encode())
    if plot_path is not None:
        from .plotting.figures import incline_figure, save

        save(incline_figure(results), plot_path)
        click.echo(f"v against theta -> {plot_path}", err=True)
    return 0 if all(r.converged for r in results) else 1


def _incline_csv(results):
    from .science.incline import InclineResult

    buffer = io.StringIO()
    import csv

    writer = csv.DictWriter(buffer, fieldnames=InclineResult.JSON_KEYS, lineterminator="\n")
    writer.writeheader()
    for r in results:
        writer.writerow({k: ("" if v is None else v) for k, v in r.to_json_dict().items()})
    return buffer.getvalue()


@main.command("incline-fit")
@click.argument("data", metavar="DATA", type=click.Path(exists=True, dir_okay=False))
@click.option("--fit", "names", multiple=True, required=True,
              help="A parameter to fit (R, E0, Einf, tau, dgamma, sigma0); repeat for two. The SI options give "
                   "the starting values.")
@click.option("--weight", type=float, required=True, callback=_finite("--weight"),
              help="Weight of the cylinder per unit length f, N/m.")
@_si_system_options
@click.option("--tol", type=float, default=1e-3, show_default=True, help="Relative accuracy of each BEM solve.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def incline_fit(data, names, weight, R, E0, Einf, nu, tau, dgamma, sigma0, material_file, tol, as_json):
    """Fit model parameters to measured steady speeds on an incline, by least squares in ln v.

    DATA is a CSV with the columns theta_deg, v_m_per_s and side (on or under).

    Example: rollsweep incline-fit data.csv --fit dgamma --fit tau --weight 2 --R 0.01 --E0 1e6 --Einf 1e9
    --nu 0.5 --tau 0.01 --dgamma 0.05 --sigma0 6e4
    """
    from .science.incline import fit_incline, incline_case, read_incline_data

    points = read_incline_data(data)
    system, material = _si_system(dict(R=R, E0=E0, Einf=Einf, nu=nu, tau=tau, dgamma=dgamma, sigma0=sigma0),
                                  material_file)
    for pt in points:
        incline_case(system, weight, pt["theta_deg"], pt["side"] == "under")
    fit = fit_incline(system, weight, points, names, tol, material)
    if as_json:
        click.echo(json.dumps({"parameters": fit.parameters, "uncertainty": fit.uncertainty,
                               "residuals": fit.residuals, "rms": fit.rms, "points": fit.points,
                               "evaluations": fit.evaluations, "converged": fit.converged, "reason": fit.reason}))
    elif not fit.converged:
        click.echo(f"not converged: {fit.reason}")
    else:
        for name, value in fit.parameters.items():
            click.echo(f"{name:>7} = {value:.6g} +- {fit.uncertainty[name]:.2g}")
        click.echo(f"rms of ln(v_model/v) = {fit.rms:.3g} over {len(points)} points, {fit.evaluations} model "
                   "evaluations")
        for pt, r in zip(fit.points, fit.residuals):
            click.echo(f"  theta = {pt['theta_deg']:>6g} {pt['side']:>5}: v = {pt['v_m_per_s']:.4g}, model "
                       f"{pt['v_model_m_per_s']:.4g} m/s, residual {r:+.3f}")
    return 0 if fit.converged else 1


def _refuse(options, why):
    """BadParameter for the first of the (value, option) pairs that was given."""
    for value, name in options:
        if value is not None:
            raise click.BadParameter(why, param_hint=name)


def _require(options):
    """MissingParameter for the first of the (value, option) pairs that was not given."""
    for value, name in options:
        if value is None:
            raise click.MissingParameter(param_hint=f"'{name}'", param_type="option")


def _write_atomically(path, data):
    """Write a file so that a crash never leaves it half-written."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "wb") as fh:
        fh.write(data)
    os.replace(tmp, path)


def _solve_adhesionless(lam, k, load, V0, tol, atol, n_elements, length, as_json, fields_path):
    """``solve --adhesion none``: mu R/a0 depends on V0 and k alone (docs/model.md §5)."""
    from .solvers import SolverSettings, get_method

    _refuse(((lam, "--lam"), (load, "--W"), (n_elements, "--N"), (length, "--L"), (fields_path, "--fields")),
            "not used with --adhesion none (mu R/a0 depends on V0 and k alone)")
    settings = SolverSettings(tol=tol, atol=atol, names=SETTING_OPTIONS)
    values = {"k": check_k(k, "--k"), "V0": check_V0(V0, "--V0")}
    result = get_method("adhesionless").solve(values, settings)
    if as_json:
        click.echo(json.dumps(result.to_json_dict()))
    elif result.converged:
        click.echo(f"adhesion-free rolling, k = {k:g}, V0 = {V0:g}\n"
                   f"mu R/a0     = {result.mu_R_over_a0:.6g} +- {result.error_estimate:.2g} "
                   f"(moment: {result.mu_R_over_a0_moment:.6g})\n"
                   f"contact     = [{result.x_trailing:.5g}, {result.x_leading:.5g}] a0: half-width "
                   f"{result.half_width:.5g} a0, centre {result.offset:+.5g} a0\n"
                   f"N = {result.N}, {result.iterations} linear solves ({result.method}), {result.seconds:.3f} s")
    else:
        click.echo(f"adhesion-free rolling, k = {k:g}, V0 = {V0:g}\nnot converged: {result.reason}")
    return 0 if result.converged else 1


def _low_speed_limit(lam, k, load, V0, tol, atol, n_elements, length, as_json, fields_path, si):
    """``solve --low-speed-limit``: c = lim F_T*/V0 from one relaxed solve (rollsweep/solvers/lowspeed.py)."""
    from .solvers import SolverSettings, get_method

    _refuse(((V0, "--V0"), (n_elements, "--N"), (length, "--L"), (fields_path, "--fields"), (si or None, "--si")),
            "not used with --low-speed-limit (the limit V0 -> 0 of the dimensionless case)")
    _require(((lam, "--lam"), (k, "--k"), (load, "--W")))
    settings = SolverSettings(tol=tol, atol=atol, names=SETTING_OPTIONS)
    tabor, k, load, _ = validate_problem(lam, k, load, 1.0, names=("--lam", "--k", "--W", "--V0"))
    result = get_method("low_speed_limit").solve({"lam": tabor, "k": k, "W": load}, settings)
    if as_json:
        click.echo(json.dumps(result.to_json_dict()))
    elif result.converged:
        load_text = f"{result.W:.6g}" + (" (relaxed pull-off)" if result.pulloff else "")
        click.echo(f"lam = {result.lam:g}, k = {result.k:g}, W = {load_text}: the limit V0 -> 0\n"
                   f"F_T*/V0     -> {result.FT_star_over_V0:.6g} +- {result.error_estimate:.2g}"
                   + (f" (order {result.order:.2f})" if result.order is not None else "") + "\n"
                   f"alpha (eq. 21) = {result.alpha_low:.6g}, exact: F_T* = (2 pi)^2 alpha^2 lam^2 V0 as V0 -> 0\n"
                   f"N = {result.N}, {result.iterations} Newton iterations, {result.seconds:.3f} s"
                   + ("" if result.accuracy_met else f"; {result.reason}"))
    else:
        click.echo(f"lam = {lam}, k = {k}, W = {load}: the limit V0 -> 0\nnot converged: {result.reason}")
    return 0 if result.converged else 1


def _write_npz(path, result):
    """Write the fields atomically: a crash never leaves a half-written file."""
    import numpy as np

    buffer = io.BytesIO()
    np.savez_compressed(buffer, **result.fields.as_dict(), **{
        key: value for key, value in result.to_json_dict().items()
        if isinstance(value, (int, float)) and not isinstance(value, bool)})
    _write_atomically(path, buffer.getvalue())


if __name__ == "__main__":  # pragma: no cover
    main()
