"""The ``lyapcert`` command line. Run ``lyapcert COMMAND --help`` for each command."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from lyapcert.core import interrupt
from lyapcert.core.version import __version__
from lyapcert.core.errors import InputError, IntegrationError, LyapcertError, RecheckError
from lyapcert.core.limits import (MAX_BERNSTEIN_COEFFICIENTS, MAX_CLAIM_MATRIX_SIZE, MAX_CLAIM_VARIABLES, MAX_DEGREE,
                                  MAX_PROOF_RUNS, MAX_RUN_COORDINATES, MAX_WORKERS)
from lyapcert.core.outputs import check_output_directory, check_output_file, safe_file_stems, write_atomic
from lyapcert.core.results import jsonable
from lyapcert.core.text import VisibleStream, visible

EXIT_OK, EXIT_REFUTED, EXIT_USAGE, EXIT_INCONCLUSIVE = 0, 1, 2, 3


def _progress(enabled: bool):
    if not enabled or not sys.stderr.isatty():
        return None
    started = time.perf_counter()

    def say(message: str):
        sys.stderr.write(f"\r\033[K[{time.perf_counter() - started:6.1f} s] {visible(message[:100])}")
        sys.stderr.flush()

    return say


def _clear_progress(say):
    if say is not None:
        sys.stderr.write("\r\033[K")
        sys.stderr.flush()


def _load(proof_id: str, gains_path: str):
    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.registry import get_proof

    proof = get_proof(proof_id)
    return proof, load_gain_file(gains_path, proof.schema, proof.id)


def cmd_list(args) -> int:
    from lyapcert.registry import proof_listing, shipped_gain_files

    for proof in proof_listing():
        files = shipped_gain_files(proof["id"])
        print(f"{proof['id']}: {proof['title']}")
        print(f"    {len(proof['obligations'])} obligations ({', '.join(proof['obligations'])})")
        print(f"    gain sets: {', '.join(f.name for f in files) or 'none'}")
        if proof["objectives"]:
            print(f"    synthesis objectives: {', '.join(proof['objectives'])}")
    return EXIT_OK


def cmd_show(args) -> int:
    from lyapcert.registry import get_proof

    proof = get_proof(args.proof)
    print(f"{proof.id} — {proof.title}\npaper: {proof.paper}\nspec: {proof.spec}\nconclusion: {proof.conclusion}\n")
    for o in proof.obligations:
        deps = f"  (needs {', '.join(o.depends_on)})" if o.depends_on else ""
        print(f"{o.id:<5} [{o.kind.value}; {o.method}; requires {o.required.value}] {o.label}{deps}")
        print(f"      {o.statement}\n      {o.math}")
    print("\nGain file fields:\n" + proof.schema.describe())
    if proof.synthesis:
        print("\nSynthesis objectives:")
        for name, text in proof.synthesis.objectives.items():
            print(f"  {name}: {text}")
        print("Synthesis options (--option NAME=VALUE):")
        for name, (text, default) in proof.synthesis.options.items():
            print(f"  {name}: {text} (default {default})")
    return EXIT_OK


def cmd_verify(args) -> int:
    from lyapcert.engine.obligation_units import verify_on
    from lyapcert.junit import junit_xml
    from lyapcert.engine.runner import exit_status
    from lyapcert.registry import get_proof
    from lyapcert.report import format_report, write_json


    json_path = check_output_file(args.json, "--json")
    junit_path = check_output_file(args.junit, "--junit")
    html_path = check_output_file(args.html, "--html")
    proof, gains = _load(args.proof, args.gains)
    only = set(args.only.split(",")) if args.only else None
    if only:
        unknown = only - {o.id for o in proof.obligations}
        if unknown:
            raise InputError(f"--only: unknown obligation(s) {', '.join(sorted(unknown))} of {proof.id}")
    say = _progress(not args.quiet)
    with _verify_pool(args) as pool:
        report = verify_on(pool, proof, gains, progress=say, only=only, load_proof=get_proof)
    _clear_progress(say)
    status = exit_status(report)
    print(format_report(report, exit_code=status))
    if json_path is not None:
        write_json(report, json_path)
        print(f"result written to {json_path}")
    if junit_path is not None:
        write_atomic(junit_path, junit_xml([report.to_dict()]))
        print(f"JUnit report written to {junit_path}")
    if html_path is not None:
        from lyapcert.html_report import report_figures, report_html

        say = _progress(not args.quiet)
        figures, note = report_figures(proof, gains, report.results, progress=say) if only is None else \
            ([], "no figures: --only checked a selection")
        _clear_progress(say)
        write_atomic(html_path, report_html(report.to_dict(), figures, note))
        print(f"HTML report written to {html_path}")
    if args.print_expected:
        print("\n[expected]")
        for obligation_id, result in report.results.items():
            print(f'{obligation_id} = "{result.verdict.value}"')
    return status


@contextmanager
def _verify_pool(args):
    """The executor of one gain set's work, also for its batches of runs: --scheduler, or --workers N; by default
    a local cluster sized to the machine's cores, started only when a split is estimated to pay
    (engine.obligation_units.verify_on, engine.execution.adaptive_map)."""
    from lyapcert.engine.execution import ambient, executor

    with executor(args.workers, args.scheduler, lazy=True) as pool, ambient(pool):
        yield pool


def cmd_simulate(args) -> int:
    from lyapcert.engine.runner import build_context

    check_output_file(args.json, "--json")
    proof, gains = _load(args.proof, args.gains)
    if proof.simulation is None:
        raise InputError(f"proof '{proof.id}' declares no simulation")
    if proof.simulation.figures == "file":
        check_output_file(args.plot, "--plot")
        if args.plot and Path(args.plot).suffix.lower() != ".png":
            raise InputError(f"--plot: expected a file name ending in .png, found {args.plot}")
    else:
        check_output_directory(args.plot, "--plot")
        if args.plot and Path(args.plot).suffix.lower() == ".png":
            raise InputError(f"--plot: proof '{proof.id}' writes one PNG per figure group; expected a directory, "
                             f"found {args.plot}")
        if args.plot and Path(args.plot).exists() and not Path(args.plot).is_dir():
            raise InputError(f"--plot: {args.plot} exists and is not a directory")
    say = _progress(True)
    with _verify_pool(args):
        ctx = build_context(proof, gains, progress=say)
        report = proof.simulation.report(ctx)
    _clear_progress(say)
    print(f"{proof.id}: {report.get('title', 'simulation')} — gain set {gains.name}")
    for key, value in report["assumptions"].items():
        print(f"  assumption: {key}: {value}")
    print()
    print("\n".join(report["lines"]))
    if args.plot:
        paths = report["plot"](Path(args.plot), visible(f"{proof.id} — {gains.name}"))
        print(f"\n{'plot' if proof.simulation.figures == 'file' else 'figures'} written: "
              f"{', '.join(str(p) for p in paths)}")
    if args.json:
        write_atomic(args.json, json.dumps(jsonable(report["summary"]), indent=2) + "\n")
        print(f"runs written to {args.json}")
    if report["ok"]:
        print("\nconfirmed: every run behaves as the theorem claims (exit 0)")
        return EXIT_OK
    reasons = report.get("why") or ["a run contradicts the theorem's claim (see the table above)"]
    print("\nnot confirmed (exit 1): " + "; ".join(reasons))
    return EXIT_REFUTED


def _parse_options(items, flag: str = "--option"):
    options = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise InputError(f"{flag}: expected NAME=VALUE, found {item!r}")
        options[name] = value
    return options


def cmd_synthesize(args) -> int:
    import tomllib

    from lyapcert.registry import get_proof
    from lyapcert.report import format_report
    from lyapcert.engine.synthesis import synthesize

    proof = get_proof(args.proof)
    base = None
    if args.base:
        from lyapcert.core.errors import GainFileError
        from lyapcert.core.gainfile import read_gain_text

        try:
            base = tomllib.loads(read_gain_text(args.base))
        except GainFileError as exc:
            raise InputError(f"--base: {args.base}: expected {exc.expected}, found {exc.found}") from None
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"--base: {args.base}: not valid TOML ({exc})") from None
    out = check_output_file(args.out, "--out")
    say = _progress(True)
    with _verify_pool(args) as pool:
        report, document, evidence = synthesize(proof, base, args.objective, _parse_options(args.option), out,
                                                force=args.force, progress=say, pool=pool, load_proof=get_proof,
                                                base_path=Path(args.base) if args.base else None)
    _clear_progress(say)
    print(format_report(report))
    print(f"\nsynthesized: {document['description']}")
    print(f"gains: {document['gains']}")
    print(f"written to {out}" if out else "(no --out given: nothing written)")
    return EXIT_OK


def _configure_cache(args) -> bool:
    from lyapcert.core import cache

    enabled = not getattr(args, "no_cache", False)
    cache.configure(enabled)
    return enabled


def _unit_name(proof_id: str, path: str) -> str:
    stem = Path(path).stem
    return f"{proof_id}.{stem.split('.', 1)[1] if stem.startswith(proof_id + '.') else stem}"


def _share_groups(units: list) -> list[list]:
    """Units of work for check: the sets of proofs in one share group together (in order), others alone."""
    from lyapcert.registry import proof_listing

    group_of = {p["id"]: p.get("share_group") for p in proof_listing()}
    groups, index = [], {}
    for unit in units:
        key = group_of.get(unit[0])
        if key is None:
            groups.append([unit])
        elif key in index:
            groups[index[key]].append(unit)
        else:
            index[key] = len(groups)
            groups.append([unit])
    return groups


def cmd_check(args) -> int:
    from lyapcert.engine.execution import default_workers, executor
    from lyapcert.gainset_check import check_gain_sets, cost_hints, record_costs, user_gain_units
    from lyapcert.progress import CheckProgress
    from lyapcert.registry import get_proof, proof_ids, shipped_gain_files
    from lyapcert.junit import junit_xml
    from lyapcert.report import format_check_table, write_json

    junit_path = check_output_file(args.junit, "--junit")
    json_dir = check_output_directory(args.json, "--json")
    html_dir = check_output_directory(args.html, "--html")
    if args.proof:
        for proof_id in args.proof:
            if proof_id not in proof_ids():
                get_proof(proof_id, option="--proof")  # raises, naming the known proofs
    if args.gains:  # the user's own files (with --proof: only those of these proofs)
        units = [u for u in user_gain_units(args.gains) if not args.proof or u[0] in args.proof]
        selected = list(dict.fromkeys(u[0] for u in units))
    else:
        selected = list(dict.fromkeys(args.proof)) if args.proof else proof_ids()
        units = [(proof_id, str(path)) for proof_id in selected for path in shipped_gain_files(proof_id)]
    if not units and args.gains:
        raise InputError("--gains: no gain file of the proofs named by --proof")
    if not units:
        print("no shipped gain sets found: nothing was checked", file=sys.stderr)
        return EXIT_REFUTED
    cache_enabled = not args.no_cache
    hints = cost_hints()
    groups = _share_groups(units)
    names = [", ".join(_unit_name(*u) for u in group) for group in groups]
    # unknown cost first, then longest first: a hint for the queue, never for the results
    priorities = [sum(hints.get(_unit_name(*u), 1e9) for u in group) for group in groups]
    # by default one worker per core, but no more workers than proofs: the sets of one proof share their
    # derivations in one process, which measured faster than two workers each deriving everything again
    workers = args.workers if args.workers is not None else min(default_workers(), len(selected))
    with executor(workers, args.scheduler) as pool:
        progress = CheckProgress(len(units), where=pool.where)
        try:
            done = pool.map(check_gain_sets, [(group, cache_enabled, html_dir is not None) for group in groups],
                            names=names,
                            on_event=progress.event, priorities=priorities)
        finally:
            progress.close()
    by_unit = {unit: outcome for group, outcomes in zip(groups, done) for unit, outcome in zip(group, outcomes)}
    outcomes = [by_unit[u] for u in units]  # the table in proof and gain-set order
    record_costs(outcomes)
    rows = [row for outcome in outcomes for row in outcome["rows"]]
    failures = sum(outcome["failures"] for outcome in outcomes)
    print(format_check_table(rows))
    reused = sum(1 for outcome in outcomes if outcome.get("from_cache"))
    print(f"\n{len(units)} gain set(s), {len(rows)} obligation checks, {failures} not as expected "
          f"({time.perf_counter() - progress.started:.1f} s; {pool.where}"
          + (f"; {reused} set(s) unchanged since a cached check, not recomputed" if reused else "") + ")")
    # a gain set's name comes from its file: the files it names stay inside the folder asked for
    stems = safe_file_stems([outcome["unit"] for outcome in outcomes])
    if json_dir is not None:
        for outcome, stem in zip(outcomes, stems):
            write_json(outcome["body"], json_dir / f"{stem}.json")
        print(f"results written to {json_dir}/")
    if junit_path is not None:
        write_atomic(junit_path, junit_xml([outcome["body"] for outcome in outcomes]))
        print(f"JUnit report written to {junit_path}")
    if html_dir is not None:
        from lyapcert.html_report import index_html

        html_dir.mkdir(parents=True, exist_ok=True)
        entries = []
        for outcome, stem in zip(outcomes, stems):
            page = f"{stem}.html"
            write_atomic(html_dir / page, outcome["html"])
            entries.append((page, outcome["proof"], outcome["gain_set"], outcome["verdict"], len(outcome["rows"]),
                            outcome["failures"]))
        write_atomic(html_dir / "index.html", index_html(entries))
        print(f"HTML reports written to {html_dir}/ (open index.html)")
    return EXIT_OK if failures == 0 else EXIT_REFUTED


def cmd_recheck(args) -> int:
    from lyapcert.arm_result import ARM_FORMAT
    from lyapcert.recheck import recheck_body, read_result, rerun

    body = read_result(args.result)
    if body.get("format") == ARM_FORMAT:
        return _recheck_arm(body, args)
    say = _progress(True)
    try:
        outcome = recheck_body(body, rederive=not args.quick, progress=say)
    except RecheckError as exc:
        raise RecheckError(f"{args.result}: {exc}") from None
    if args.rerun and outcome.ok:
        rerun(body, outcome, progress=say)
    _clear_progress(say)
    for obligation_id, label, reason in outcome.failures:
        print(f"FAILED {obligation_id} {label}: {reason}")
    for obligation_id, verdict, reason in outcome.not_rechecked:
        print(f"not re-checkable offline: {obligation_id} {verdict} ({reason})")
    for obligation_id, recorded, again in outcome.rerun or []:
        print(f"re-run: {obligation_id} {again}{'' if again == recorded else f' (the result says {recorded})'}")
    for note in outcome.notes:
        print(f"note: {note}")
    if args.rerun and not outcome.ok:
        print("note: nothing re-run: the offline checks already failed")
    derived = (f"not re-derived ({'--quick' if args.quick else 'the checks above already fail'})"
               if outcome.rederive_seconds is None else
               f"{len(outcome.rederived)} proved/refuted verdict(s) re-derived offline from the embedded gain document "
               f"in {outcome.rederive_seconds:.1f} s")
    print(f"{args.result}: digest {'ok' if outcome.digest_ok else 'MISMATCH'} (a digest anyone can recompute: it "
          f"detects accidents, not forgery), structure checked against the proof, {outcome.checked} exact "
          f"certificate(s) re-checked, {derived}, "
          + (f"{len(outcome.rerun)} re-run with the solver and simulations, " if outcome.rerun is not None else "")
          + f"{len(outcome.not_rechecked)} verdict(s) not re-checkable offline, {len(outcome.failures)} failure(s)")
    return EXIT_OK if outcome.ok else EXIT_REFUTED


def _recheck_arm(body: dict, args) -> int:
    """``recheck`` of an ``arm --json`` result: the URDF beside it, the domain, each bracket re-derived offline."""
    from lyapcert.arm_result import recheck_arm
    from lyapcert.progress import StepProgress

    if args.rerun:
        raise InputError("--rerun: an arm result has nothing that needs a solver or a simulation to re-run")
    progress = StepProgress()
    outcome = recheck_arm(body, Path(args.result), rederive=not args.quick, progress=progress)
    progress.clear()
    for where, reason in outcome.failures:
        print(f"FAILED {where}: {reason}")
    for name, reason in outcome.not_rechecked:
        print(f"not re-checkable offline: {name} ({reason})")
    for note in outcome.notes:
        print(f"note: {note}")
    print(f"{args.result}: digest {'ok' if outcome.digest_ok else 'MISMATCH'} (a digest anyone can recompute: it "
          f"detects accidents, not forgery), {len(outcome.rederived)} bracket(s) re-derived offline with no solver "
          f"({', '.join(outcome.rederived) or 'none'}) in {outcome.seconds:.1f} s, {len(outcome.not_rechecked)} not "
          f"re-checkable offline, {len(outcome.failures)} failure(s)")
    return EXIT_OK if outcome.ok else EXIT_REFUTED


def _parse_vars(items):
    variables = {}
    for item in items or []:
        name, sep, rest = item.partition("=")
        lo, sep2, hi = rest.partition(":")
        if not sep or not sep2 or not name.isidentifier():
            raise InputError(f"--var: expected NAME=LO:HI (e.g. x=-1:1 or q=0:2*pi), found {item!r}")
        if name in variables:
            raise InputError(f"--var: {name} is declared twice ({name}={':'.join(variables[name])} and {item})")
        variables[name] = (lo, hi)
    return variables


def _arm_table(args) -> tuple[dict, str]:
    """The [model] table of ``lyapcert arm``: a URDF file with the options, or a TOML file holding [model]."""
    import tomllib

    path = Path(args.model)
    if path.suffix.lower() == ".urdf":
        table = {"urdf": str(path.resolve())}
        if args.base:
            table["base"] = args.base
        if args.tip:
            table["tip"] = args.tip
        if args.lock:
            table["lock"] = _parse_options(args.lock, "--lock")
        if args.gravity:
            table["gravity"] = [g.strip() for g in args.gravity.split(",")]
        return table, str(path)
    if path.suffix.lower() != ".toml":
        raise InputError(f"MODEL: expected a .urdf file or a .toml file with a [model] table, found {args.model}")
    if args.base or args.tip or args.lock or args.gravity:
        raise InputError("--base, --tip, --lock and --gravity go with a .urdf MODEL; a .toml file's [model] table "
                         "holds them")
    from lyapcert.core.errors import GainFileError
    from lyapcert.core.gainfile import read_gain_text

    try:
        document = tomllib.loads(read_gain_text(path))
    except GainFileError as exc:
        raise InputError(f"MODEL: {path}: expected {exc.expected}, found {exc.found}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"MODEL: {path}: not valid TOML ({exc})") from None
    if "model" not in document:
        raise InputError(f"{path}: no [model] table")
    return document["model"], str(path)


#: the exit status of a run stopped by a signal, as a shell reports one (128 + the signal's number)
_SIGNAL_EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}


def cmd_arm(args) -> int:
    import dataclasses

    from lyapcert.arm_gains import SETPOINT_PROOFS, check_template, suggestions, template
    from lyapcert.arm_result import arm_body
    from lyapcert.checks.arm_constants import arm_constants, gamma_bracket
    from lyapcert.core.gainfile import dump_gain_document
    from lyapcert.core.offline import recording
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES
    from lyapcert.models.robot_table import arm_from_model_table, urdf_path_rebased
    from lyapcert.papers.passivity.rigid import configuration_box
    from lyapcert.progress import StepProgress

    json_path = check_output_file(args.json, "--json")
    out_path = check_output_file(args.out, "--out")
    if not 0 < args.gap < 1:
        raise InputError(f"--gap: expected a relative gap between 0 and 1, found {args.gap}")
    if args.max_cells is not None and args.max_cells < 1:
        raise InputError(f"--max-cells: expected a positive number of cells, found {args.max_cells}")
    if args.time_limit is not None and not args.time_limit > 0:
        raise InputError(f"--time-limit: expected a positive number of seconds, found {args.time_limit}")
    if args.template is not None:
        check_template(args.template)
    if out_path is not None and args.template is None:
        raise InputError("--out: writes a --template PROOF; give the proof")
    if out_path is not None and out_path.exists() and not args.force:
        raise InputError(f"--out: {out_path} exists (--force overwrites it)")
    table, source = _arm_table(args)
    progress = StepProgress()
    started = time.perf_counter()
    tolerances = DEFAULT_TOLERANCES if args.max_cells is None else dataclasses.replace(
        DEFAULT_TOLERANCES, region_max_cells=args.max_cells)
    # a stop request (Ctrl-C, SIGTERM, --time-limit) from here on ends the work with the brackets that hold
    with interrupt.keep_what_holds(args.time_limit), recording() as solves:
        arm = arm_from_model_table(table, source)
        prismatic = tuple(j for j in arm.description.dof if arm.description.joint(j).kind == "prismatic")
        if args.template in SETPOINT_PROOFS and prismatic:
            raise InputError(f"--template {args.template}: the proof refuses the prismatic joint '{prismatic[0]}' "
                             f"(its bounds read every joint over the full circle); lock it: --lock {prismatic[0]}=VALUE")
        _print_arm(arm)
        constants = arm_constants(arm, relative_gap=args.gap, tolerances=tolerances, progress=progress)
        extra = []
        circle = configuration_box(arm.model.q)
        if args.template in SETPOINT_PROOFS and interrupt.stop_reason() is None:
            if (arm.domain.lower, arm.domain.upper) == (circle.lower, circle.upper):
                extra.append(dataclasses.replace(next(c for c in constants if c.name == "gamma"), name="gamma_circle"))
            else:  # the set-point theorems are global: their γ is over every joint's full circle
                progress("γ over every joint's full circle, for the template")
                extra.append(dataclasses.replace(gamma_bracket(dataclasses.replace(arm, domain=circle),
                                                               relative_gap=args.gap, tolerances=tolerances,
                                                               progress=progress), name="gamma_circle"))
        stopped = interrupt.stop_reason()
    progress.clear()
    _print_constants(constants + extra, args.gap)
    brackets = {c.name: c for c in constants + extra}
    print("\nwhat each own-arm proof needs of its gains (ε = 1/100, their default margin):")
    for line in suggestions(brackets, gamma_domain="over the domain above", prismatic=prismatic):
        print(f"  {line}")
    if json_path is not None:
        body = arm_body(arm=arm, table=table, source=source, json_path=json_path, relative_gap=args.gap,
                        tolerances=tolerances, constants=constants, extra=extra, solves=solves, stopped=stopped,
                        seconds=time.perf_counter() - started)
        write_atomic(json_path, json.dumps(jsonable(body), indent=2) + "\n")
        print(f"\nresult written to {json_path}" + (" (its open brackets marked)" if stopped else ""))
    if args.template is not None and stopped is not None:
        print(f"\nno template of {args.template} written: the run ended early, before every constant it reads")
    elif args.template is not None:
        document, header = template(args.template, table, arm.model.n, arm.domain, brackets)
        where = out_path.resolve().parent if out_path else Path.cwd()
        document = urdf_path_rebased(document, Path(source).resolve().parent, where)
        text = dump_gain_document(document, header=header)
        if out_path is None:
            print(f"\ntemplate of {args.template} (give --out FILE to write it):\n{text}")
        else:
            write_atomic(out_path, text)
            print(f"\ntemplate of {args.template} written to {out_path}: lyapcert verify {args.template} --gains "
                  f"{out_path}")
    if stopped is not None:
        print(f"\nended early, {stopped}: the brackets shown hold, the open ones marked with why "
              f"(exit {_SIGNAL_EXIT.get(interrupt.stop_signal(), EXIT_INCONCLUSIVE)})")
        return _SIGNAL_EXIT.get(interrupt.stop_signal(), EXIT_INCONCLUSIVE)
    if all(c.status == "proved" for c in constants):
        return EXIT_OK
    print("\nnot every bracket closed to the gap (exit 3): the brackets shown still hold, and each open one says why")
    return EXIT_INCONCLUSIVE


def _print_arm(arm) -> None:
    description = arm.description
    print(f"arm {description.name}: {arm.model.n} moving joints from '{description.base}' to '{description.tip}' "
          f"(gravity {[str(g) for g in arm.gravity]} m/s²)")
    for line in arm.domain_text():
        print(f"  {line}")
    for note in description.notes:
        print(f"  note: {note}")
    sys.stdout.flush()


def _print_constants(constants: list, gap: float) -> None:
    print(f"\ncertified over the domain (relative gap {gap:g}):")
    for c in constants:
        label = "γ circle" if c.name == "gamma_circle" else c.name
        meaning = c.meaning + (" over every joint's full circle" if c.name == "gamma_circle" else "")
        if c.status == "not computed":
            print(f"  {label:<8} = {meaning}: not computed ({c.reason})")
            continue
        lower = "(−∞" if c.lower is None else f"[{c.lower:.10g}"
        upper = "+∞)" if c.upper is None else f"{c.upper:.10g}]"
        how = "joint-by-joint certificate" if c.method == "chain" else f"{c.cells} cells"
        width = "" if c.relative_width is None else f"  relative width {c.relative_width:.2e}"
        print(f"  {label:<8} = {meaning:<22} ∈ {lower}, {upper} {c.units}{width}  {c.status}  ({how}, "
              f"{c.seconds:.1f} s)")
        if c.reason:
            print(f"           open: {c.reason}")
        if c.periods:
            print("           covered over one period of " + ", ".join(f"{q} ({p})" for q, p in c.periods.items()))


def cmd_roa(args) -> int:
    from lyapcert.attraction import region_of_attraction
    from lyapcert.engine.runner import versions

    json_path = check_output_file(args.json, "--json")
    plot_path = check_output_file(args.plot, "--plot")
    if args.proof is not None or args.gains is not None:
        return _roa_of_proof(args, json_path, plot_path)
    for flag, value in (("--f", args.f), ("--V", args.V), ("--var", args.var)):
        if not value:
            raise InputError(f"{flag}: required for your own system (or give --proof ID --gains FILE for a shipped "
                             "proof's loop)")
    if args.plot and len(args.var or []) != 2:
        raise InputError("--plot: draws two-state systems only; give exactly two --var")
    if args.runs is None:
        args.runs = 200
    if args.runs < 0:
        raise InputError(f"--runs: expected a count >= 0, found {args.runs}")
    say = _progress(True)
    bracket = region_of_attraction(args.f, args.V, args.var, at=args.at, relative_width=args.width,
                                   max_cells=args.max_cells, runs=args.runs, seed=args.seed, progress=say)
    _clear_progress(say)
    print(_roa_text(bracket, args.width))
    if plot_path is not None:
        from lyapcert.engine.roa_plot import plot_roa

        plot_roa(bracket, plot_path)
        print(f"figure written to {plot_path}")
    body = {"f": args.f, "V": args.V, "variables": args.var, "at": args.at, "requested_width": args.width,
            **bracket.to_dict(), "versions": versions()}
    return _roa_exit(body, json_path, bracket.monte_carlo, bracket.status == "met")


def _roa_exit(body: dict, json_path, monte_carlo, met: bool) -> int:
    """Write a region report's JSON, and its exit status: 1 when a run from inside the certified set did not
    converge, 0 when the bracket is what was asked, 3 otherwise."""
    if json_path is not None:
        write_atomic(json_path, json.dumps(jsonable(body), indent=2) + "\n")
        print(f"result written to {json_path}")
    mc = monte_carlo
    if mc is not None and not mc["all_inside_converged"]:
        print(f"\nthe simulation disagrees with the certificate: {mc['runs_inside'] - mc['converged_inside']} runs "
              f"started in the certified set did not converge (exit 1); first: {mc['inside_failures'][:1]}")
        return EXIT_REFUTED
    return EXIT_OK if met else EXIT_INCONCLUSIVE


def _roa_of_proof(args, json_path, plot_path) -> int:
    """``roa --proof ID --gains FILE``: the proof's own region of attraction, by LaSalle (``engine.lasalle``) or by
    the obligation that certifies it (``engine.region_obligation``)."""
    from lyapcert.core.obligation import ObligationRegion
    from lyapcert.engine.lasalle import lasalle_region
    from lyapcert.engine.runner import versions

    if args.proof is None or args.gains is None:
        raise InputError("--proof and --gains: give both (a shipped proof and a gain file of it)")
    for flag, value in (("--f", args.f), ("--V", args.V), ("--var", args.var), ("--at", args.at), ("--plot", plot_path),
                        ("--max-cells", args.max_cells)):
        if value:
            raise InputError(f"{flag}: not with --proof (the proof gives the loop, V and x*)")
    if args.runs is not None and not 0 <= args.runs <= MAX_PROOF_RUNS:
        raise InputError(f"--runs: expected a count from 0 to {MAX_PROOF_RUNS} (MAX_PROOF_RUNS), found {args.runs}")
    proof, gains = _load(args.proof, args.gains)
    say = _progress(True)
    if isinstance(proof.region, ObligationRegion):
        if args.runs is not None:
            raise InputError(f"--runs: {proof.id}'s region is its obligation {proof.region.obligation}, whose "
                             "simulation check is fixed by the proof")
        from lyapcert.engine.region_obligation import obligation_region

        bracket = obligation_region(proof, gains, progress=say)
        _clear_progress(say)
        print(_obligation_region_text(bracket))
        body = {"gains": args.gains, **bracket.to_dict(), "versions": versions()}
        return _roa_exit(body, json_path, bracket.monte_carlo, bracket.status == "bracketed")
    bracket = lasalle_region(proof, gains, runs=20 if args.runs is None else args.runs, seed=args.seed, progress=say)
    _clear_progress(say)
    print(_lasalle_text(bracket))
    body = {"gains": args.gains, **bracket.to_dict(), "versions": versions()}
    return _roa_exit(body, json_path, bracket.monte_carlo, bracket.status in ("global", "bracketed"))


def _runs_and_time(lines: list, bracket, outside: str) -> str:
    """A proof's region report ends with its simulation check and its time."""
    mc = bracket.monte_carlo
    if mc is not None:
        lines.append(f"simulated: {mc['converged_inside']}/{mc['runs_inside']} runs started inside converged; "
                     f"{mc['converged_outside']}/{mc['runs_outside']} {outside} converged "
                     f"(seed {mc['seed']}, horizon {mc['horizon']:.4g} s"
                     + (f"; {mc['runs_extended']} slow run(s) given {mc['extended_horizon']:.4g} s"
                        if mc.get("runs_extended") else "") + ")")
    lines.append(f"time:      {bracket.seconds:.1f} s")
    return "\n".join(lines)


def _obligation_region_text(bracket) -> str:
    lines = [f"{bracket.proof}, {bracket.gain_set}: region of attraction by {bracket.obligation} ({bracket.verdict})",
             f"why:       {bracket.reason}"]
    over_parameters = bool(bracket.details.get("level_of"))  # the level scales a parameter box, not V
    if over_parameters:
        lines.append(f"level:     {bracket.details['level_of']}")
        proved, nothing = "every box with s <= {:.15g} has a certificate", "no box"
        witness = "no certificate at s = {:.15g}, exact Farkas certificate{}"
    else:
        proved, nothing = "V − V(x*) < {:.15g} lies in the region of attraction", "no level"
        witness = "V̇ ≥ 0 at a state with V − V(x*) ≤ {:.15g}{}"
    lines.append("proved:    " + (nothing if bracket.level_lower is None else proved.format(bracket.level_lower)))
    if bracket.level_upper is not None:
        width = "" if bracket.relative_width is None else f" (relative width {bracket.relative_width:.3g})"
        lines.append("witness:   " + witness.format(bracket.level_upper, width))
    elif bracket.level_lower is not None and not over_parameters:
        lines.append("witness:   none found (no upper end)")
    if over_parameters:
        lines.append(f"stopped:   {bracket.details.get('stop')}")
    lines += [f"also:      {reading}" for reading in bracket.details.get("also") or ()]
    if bracket.inner_ball_radius:
        lines.append(f"ball:      ‖y‖₂ <= {bracket.inner_ball_radius:.6g} lies in the certified set")
    return _runs_and_time(lines, bracket, "with parameters beyond the box" if over_parameters else "started outside it")


def _lasalle_text(bracket) -> str:
    lines = [f"{bracket.proof}, {bracket.gain_set}: region of attraction by LaSalle's principle ({bracket.status})",
             "premises:  " + ", ".join(f"{k} {v}" for k, v in bracket.premises.items())
             + (f"; invariance chain: {', '.join(f'{k}: {v}' for k, v in bracket.chain.items())}" if bracket.chain else "")]
    if bracket.proper:
        lines.append(f"proper:    {bracket.proper}")
    if bracket.status == "global":
        lines.append("proved:    every sublevel set of V lies in the region of attraction: it is the whole state space")
    elif bracket.level_lower is not None:
        lines.append(f"proved:    V − V(x*) < {bracket.level_lower:.15g} lies in the region of attraction")
    if bracket.witness is not None:
        shown = {k: round(v, 6) for k, v in bracket.witness.items() if isinstance(v, float) and k != "Vdot"}
        lines.append(f"witness:   the equilibrium {shown} with V − V(x*) ∈ [{bracket.witness['V - V(x*)'][0]:.15g}, "
                     f"{bracket.witness['V - V(x*)'][1]:.15g}] stays where it is")
    if bracket.relative_width is not None:
        lines.append(f"bracket:   [{bracket.level_lower:.15g}, {bracket.level_upper:.15g}], relative width "
                     f"{bracket.relative_width:.3g}")
    lines.append(f"why:       {bracket.reason}")
    return _runs_and_time(lines, bracket, "started above the witness's level")


def _roa_text(bracket, width) -> str:
    lines = []
    if bracket.level_lower is not None:
        lines.append(f"proved:    V − V(x*) <= {bracket.level_lower:.15g} is in the region of attraction (V̇ < 0 "
                     f"there except at x*; inside ‖x − x*‖∞ <= {bracket.domain_half_width:.6g})")
    else:
        lines.append("proved:    no level")
    if bracket.level_upper is not None:
        values = bracket.witness_values
        lines.append(f"witness:   no level from {bracket.level_upper:.15g} on: V̇ >= 0 at {bracket.witness} "
                     f"(V − V(x*) ∈ [{values['V - V(x*)'][0]}, {values['V - V(x*)'][1]}], "
                     f"V̇ ∈ [{values['Vdot'][0]}, {values['Vdot'][1]}] at 50 digits)")
    if bracket.relative_width is not None:
        lines.append(f"bracket:   [{bracket.level_lower:.15g}, {bracket.level_upper:.15g}], relative width "
                     f"{bracket.relative_width:.3g} (requested {width:g})")
    if bracket.inner_ball_radius:
        lines.append(f"ball:      ‖x − x*‖₂ <= {bracket.inner_ball_radius:.6g} lies in the certified set")
    local = bracket.local or {}
    if local.get("status") == "proved":
        lines.append(f"local:     V̇ < 0 on 0 < ‖x − x*‖∞ <= {local['radius']:.6g} (Taylor certificate)")
    cells = sum(a["cells"] for a in bracket.attempts)
    lines.append(f"cover:     {len(bracket.attempts)} level(s) tried, {cells} cells")
    mc = bracket.monte_carlo
    if mc is not None:
        fraction = mc["fraction_converged_outside"]
        lines.append(f"simulated: {mc['converged_inside']}/{mc['runs_inside']} runs started inside converged; "
                     f"{mc['converged_outside']}/{mc['runs_outside']} started outside it converged"
                     + (f" ({fraction:.1%})" if fraction is not None else "") + f" (seed {mc['seed']}, "
                     f"{mc['seconds']:.2f} s)")
    lines.append(f"status:    {bracket.status}" + (f" ({bracket.reason})" if bracket.reason else "")
                 + f", {bracket.seconds:.2f} s")
    return "\n".join(lines)


def cmd_bound(args) -> int:
    from lyapcert.claims import check_bound, check_matrix
    from lyapcert.report import witness_text
    from lyapcert.core.results import Verdict

    json_path = check_output_file(args.json, "--json")
    variables = _parse_vars(args.var)
    say = _progress(True)
    if args.matrix is not None:
        if args.expr is not None:
            raise InputError("give either EXPR or --matrix, not both")
        kind = "psd" if args.psd else "nsd" if args.nsd else None
        result = check_matrix(args.matrix, variables, kind=kind, margin=args.margin or 0, progress=say)
    else:
        if args.expr is None:
            raise InputError("EXPR is required (or --matrix)")
        result = check_bound(args.expr, variables, below=args.below, above=args.above, outside_ball=args.outside_ball,
                             progress=say, smt=args.smt, dreal=args.dreal)
    _clear_progress(say)
    cover = result.details.get("cover")
    print(f"verdict: {result.verdict.value}")
    print(f"claim: {result.message}")
    if result.witness:
        print(f"witness (re-evaluated at 50 digits): {witness_text(result.witness)}")
    if cover is not None:  # None: decided by the function's domain, before any cover
        _print_cover(result, cover)
    if json_path is not None:
        write_atomic(json_path, json.dumps({"claim": result.message, **result.to_dict()}, indent=2) + "\n")
        print(f"result written to {json_path}")
    return {Verdict.PROVED: EXIT_OK, Verdict.REFUTED: EXIT_REFUTED}.get(result.verdict, EXIT_INCONCLUSIVE)


def _print_cover(result, cover) -> None:
    local = cover.get("local")
    if local:
        print(f"equilibrium: f < 0 certified on 0 < ‖x‖∞ <= {local['radius']:.6g} by the Taylor certificate "
              f"(curvature {float(local['curvature'] or 0):.6g}, third-order bound {local['third_order_bound']})")
    if cover.get("bernstein"):  # the polynomial cover ran out of cells first
        tried = cover["bernstein"]
        print(f"Bernstein cover: {tried['cells']} cells, depth {tried['max_depth']}, stopped by {tried['stopped_by']}; "
              "then the interval cover")
    print(f"cover ({cover.get('method', 'interval')}): {cover['cells']} cells, depth {cover['max_depth']}, "
          f"{cover['seconds']:.3f} s, {cover['samples']} samples, stopped by {cover['stopped_by'] or 'witness search'}"
          + (f", {cover['excluded_cells']} cells outside the claim or local" if cover.get("excluded_cells") else ""))
    if cover.get("undecided_cells"):
        print(f"undecided: {cover['undecided_cells']} cells, volume fraction {cover['undecided_volume_fraction']:.3g}, "
              f"worst cell {cover['worst_undecided_cell']}")
    for key in ("cross_check", "dreal_cross_check"):
        cross = result.details.get(key)
        if cross:
            agrees = {True: "agrees", False: "DISAGREES", None: "no verdict to compare"}[cross.get("agrees")]
            print(f"cross-check: {cross['solver']} answered {cross['answer']}"
                  + (f" in {cross['seconds']:.2f} s" if "seconds" in cross else "") + f" ({agrees})")


#: the schemes of a Dask scheduler's address
_SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def _scheduler_problem(address: str) -> str | None:
    """What is wrong with a Dask scheduler address, or None for one of the form SCHEME://HOST[:PORT]."""
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError as exc:
        return str(exc)
    if parts.scheme not in _SCHEDULER_SCHEMES:
        return f"the scheme {parts.scheme or '(none)'} is not one of {', '.join(_SCHEDULER_SCHEMES)}"
    if not parts.hostname:
        return "no host"
    if port == 0:
        return "port 0"
    if parts.username or parts.password or parts.path not in ("", "/") or parts.query or parts.fragment:
        return "more than SCHEME://HOST:PORT"
    return None


def _check_execution(args) -> None:
    """--workers and --scheduler (or $LYAPCERT_SCHEDULER), refused before any work or connection."""
    from lyapcert.engine.execution import SCHEDULER_ENV

    workers = getattr(args, "workers", None)
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise InputError(f"--workers: expected a number of worker processes from 1 to {MAX_WORKERS} (MAX_WORKERS), "
                         f"found {workers}")
    flag, address = ("--scheduler", args.scheduler) if getattr(args, "scheduler", None) else \
        (f"${SCHEDULER_ENV}", os.environ.get(SCHEDULER_ENV) or None)
    if address is not None:
        problem = _scheduler_problem(address)
        if problem is not None:
            raise InputError(f"{flag}: expected an address such as tcp://HOST:PORT (scheme "
                             f"{', '.join(_SCHEDULER_SCHEMES)}; PORT a number from 1 to 65535), found {address!r} "
                             f"({problem})")


def _cache_option(p) -> None:
    p.add_argument("--no-cache", action="store_true", help="bypass the on-disk cache of gain-independent work "
                   "(nothing read, nothing written)")


def _execution_options(p, workers_help: str) -> None:
    p.add_argument("--workers", type=int, metavar="N", help=f"{workers_help}; at most {MAX_WORKERS}")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask cluster instead "
                   "(default: $LYAPCERT_SCHEDULER if set)")
    _cache_option(p)


_VERIFY_WORKERS_HELP = ("split the obligations over N local Dask worker processes (default: one per core, started "
                        "only when this machine's timings say a split pays, else in this process; 1: in this "
                        "process); the verdicts are the same either way")


#: the bounds on a claim's input, as --help states them (lyapcert.core.limits)
_CLAIM_LIMITS = (f"Limits (refused in one line before any work): at most {MAX_CLAIM_VARIABLES} variables "
                 f"(MAX_CLAIM_VARIABLES); each expression of degree at most {MAX_DEGREE} (MAX_DEGREE), counted without "
                 f"expanding; a polynomial's Bernstein form of at most {MAX_BERNSTEIN_COEFFICIENTS} coefficients "
                 f"(MAX_BERNSTEIN_COEFFICIENTS); variable names other than pi, E and the function names.")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lyapcert",
        description="Machine-checked Lyapunov stability proofs for robot controllers. Exit status: 0 every "
                    "obligation at its required strength, 1 refuted (or check/recheck failed), 2 usage or input "
                    "error, 3 inconclusive.",
    )
    parser.add_argument("--version", action="version", version=f"lyapcert {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("list", help="list the shipped proofs and gain sets", description="Example: lyapcert list")
    p.set_defaults(run=cmd_list)
    p = sub.add_parser("show", help="show a proof's obligations, gain-file fields and synthesis objectives",
                       description="Example: lyapcert show rigid-position-feedback")
    p.add_argument("proof", help="proof id, e.g. rigid-position-feedback")
    p.set_defaults(run=cmd_show)
    p = sub.add_parser("verify", help="check every obligation of a proof against a gain set",
                       description="Example: lyapcert verify rigid-position-feedback --gains proofs/gains/rigid-position-feedback.refuted.toml "
                                   "--json out.json --junit junit.xml")
    p.add_argument("proof", help="proof id (see 'lyapcert list')")
    p.add_argument("--gains", required=True, metavar="FILE", help="gain file (TOML)")
    p.add_argument("--json", metavar="OUT", help="write the full result (evidence, certificates) as JSON")
    p.add_argument("--junit", metavar="FILE", help="write a JUnit XML report: one test case per obligation")
    p.add_argument("--html", metavar="FILE", help="write one self-contained HTML page: the verdicts, each "
                   "obligation's evidence and the simulation figures (drawn from the runs the check made)")
    p.add_argument("--only", metavar="IDS", help="comma-separated obligation ids (their dependencies run too)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    p.add_argument("--print-expected", action="store_true",
                   help="print the verdicts as an [expected] table to record in the gain file")
    _execution_options(p, _VERIFY_WORKERS_HELP)
    p.set_defaults(run=cmd_verify)
    p = sub.add_parser("simulate", help="simulate the proof's closed loop (same symbolic model as the proof)",
                       description="Example: lyapcert simulate rigid-position-feedback --gains proofs/gains/rigid-position-feedback.refuted.toml --plot run.png")
    p.add_argument("proof")
    p.add_argument("--gains", required=True, metavar="FILE")
    p.add_argument("--plot", metavar="OUT", help="save plots: a .png file, or a directory for proofs with several "
                   "figure groups (vobcde: one PNG per group of the paper's figures)")
    p.add_argument("--json", metavar="OUT", help="write the run summary as JSON")
    _execution_options(p, "run batches of independent runs on N local Dask worker processes (default: one per "
                          "core, started only when the first run's time says it pays; 1: in this process)")
    p.set_defaults(run=cmd_simulate)
    p = sub.add_parser("synthesize", help="search gains meeting every obligation; re-verified before writing",
                       description="Example: lyapcert synthesize rigid-position-feedback --objective min-gain "
                                   "--option margin=1 --out mine.toml")
    p.add_argument("proof")
    p.add_argument("--objective", help="objective (see 'lyapcert show PROOF')")
    p.add_argument("--base", metavar="FILE", help="gain file supplying model, target and simulation settings")
    p.add_argument("--option", action="append", metavar="NAME=VALUE", help="synthesis option (repeatable)")
    p.add_argument("--out", metavar="FILE", help="where to write the synthesized gain file")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    _execution_options(p, "evaluate the search's candidate points and re-verify the synthesized set on N local "
                          "Dask worker processes (default: one per core, started only when the first point's time "
                          "or this machine's timings say it pays; 1: in this process)")
    p.set_defaults(run=cmd_synthesize)
    p = sub.add_parser("check", help="verify every shipped gain set of every proof (or your own gain files) against "
                       "its expected verdicts",
                       description="Examples: lyapcert check ; lyapcert check --proof ecf-transform ; "
                                   "lyapcert check --gains gains/ --junit junit.xml")
    p.add_argument("--proof", action="append", metavar="ID", help="only this proof (repeat for several)")
    p.add_argument("--gains", action="append", metavar="FILE|DIR", help="check these gain files instead of the "
                   "shipped ones: a file, or every TOML file with a proof = key under a directory (repeatable)")
    p.add_argument("--junit", metavar="FILE", help="write a JUnit XML report")
    p.add_argument("--json", metavar="DIR", help="write each result as DIR/<proof>.<gain set>.json")
    p.add_argument("--html", metavar="DIR", help="write DIR/index.html and one self-contained page per gain set "
                   "(verdicts, evidence, simulation figures)")
    _execution_options(p, "run the gain sets on N local Dask worker processes (default: one per core, at most "
                          "one per proof checked; 1: everything in this process)")
    p.set_defaults(run=cmd_check)
    p = sub.add_parser("arm", help="your own arm from a URDF or a DH table: its joints, domain and certified "
                       "constants Mm, MM and γ", description="Examples: lyapcert arm examples/arm3/arm3.urdf ; "
                       "lyapcert arm ur5.urdf --lock wrist_3_joint=0 --json ur5.json ; lyapcert arm mine.toml")
    p.add_argument("model", metavar="MODEL", help="a .urdf file, or a .toml file with a [model] table (urdf = ... or "
                   "dh = [...]; see docs)")
    p.add_argument("--base", metavar="LINK", help="the base link (default: the URDF's root)")
    p.add_argument("--tip", metavar="LINK", help="the tip link (default: the end of the one chain of moving joints)")
    p.add_argument("--lock", action="append", metavar="JOINT=VALUE", help="hold a joint fixed (repeatable)")
    p.add_argument("--gravity", metavar="GX,GY,GZ", help="gravity in the base frame [m/s²] (default 0,0,-981/100)")
    p.add_argument("--gap", type=float, default=1e-4, help="relative gap each bracket is closed to (default 1e-4)")
    p.add_argument("--json", metavar="OUT", help="write the arm and its brackets as JSON")
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES

    p.add_argument("--max-cells", type=int, metavar="N", help="cells per cover before it stops with the bracket it has "
                   f"(default {DEFAULT_TOLERANCES.region_max_cells})")
    p.add_argument("--time-limit", type=float, metavar="SECONDS", help="stop after this long with the brackets that "
                   "hold, the open ones marked (exit 3); Ctrl-C (exit 130) and SIGTERM (exit 143) do the same, a "
                   "second one stops at once")
    p.add_argument("--template", metavar="PROOF", help="also write a gain file of this own-arm proof for the arm "
                   "(rigid-position-feedback, elastic-motor-feedback, elastic-link-feedback, vobcde-known-robot), "
                   "its gains from the certified constants with a stated margin")
    p.add_argument("--out", metavar="FILE", help="where --template writes the gain file (default: printed)")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(run=cmd_arm)
    p = sub.add_parser("bound", help="decide a claim of your own over a box: f < C, f > C, or a matrix ⪰ / ⪯ 0",
                       description="Examples: lyapcert bound 'x**2 + y**2 - 3' --var x=-1:1 --var y=-1:1 --below 0 ; "
                                   "lyapcert bound --matrix '[[2, sin(q)], [sin(q), 2]]' --var q=0:2*pi --psd. "
                                   + _CLAIM_LIMITS + f" --matrix: at most {MAX_CLAIM_MATRIX_SIZE} rows "
                                   "(MAX_CLAIM_MATRIX_SIZE).")
    p.add_argument("expr", nargs="?", metavar="EXPR", help="scalar sympy expression in the declared variables")
    p.add_argument("--var", action="append", metavar="NAME=LO:HI", help="a variable and its range (repeatable)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--below", metavar="C", help="claim EXPR < C on the box")
    group.add_argument("--above", metavar="C", help="claim EXPR > C on the box")
    p.add_argument("--outside-ball", metavar="R", help="claim only where ‖x‖₂ >= R")
    p.add_argument("--matrix", metavar="'[[...],[...]]'", help="symmetric matrix expression instead of EXPR")
    kind = p.add_mutually_exclusive_group()
    kind.add_argument("--psd", action="store_true", help="claim the matrix ⪰ margin·I")
    kind.add_argument("--nsd", action="store_true", help="claim the matrix ⪯ −margin·I")
    p.add_argument("--margin", metavar="M", help="named margin of --psd/--nsd (default 0)")
    p.add_argument("--smt", action="store_true", help="cross-check a scalar claim with cvc5 (pip install lyapcert[smt])")
    p.add_argument("--dreal", action="store_true", help="cross-check a scalar claim with dReal where 'import dreal' "
                   "works (δ-sat counts only after re-evaluation); a one-line skip message elsewhere")
    p.add_argument("--json", metavar="OUT", help="write the result as JSON")
    p.set_defaults(run=cmd_bound)
    p = sub.add_parser("roa", help="a certified region of attraction of your own system: the largest level of V "
                       "on which V̇ < 0, bracketed", description="Example: lyapcert roa --f '[-x2, x1 + (x1**2 - 1)*x2]' "
                       "--V '3/2*x1**2 - x1*x2 + x2**2' --var x1 --var x2 --width 1e-9 --json out.json; or a shipped set-point "
                       "proof's own loop, by LaSalle's principle from its results: lyapcert roa --proof "
                       "rigid-position-feedback --gains examples/rigid-hanging-weak-gain.toml; or paper 001's "
                       "certified sublevel set on M: lyapcert roa --proof pfp-candidate --gains "
                       "proofs/gains/pfp-candidate.gb.toml. Exit status: "
                       "0 the bracket meets --width (with --proof: a region is certified), 3 a budget ran out first "
                       "(the bracket reached is still reported; with --proof: no region), 2 bad input, 1 a "
                       "simulation from inside the certified set did not converge. " + _CLAIM_LIMITS
                       + f" --runs × variables at most {MAX_RUN_COORDINATES} (MAX_RUN_COORDINATES); with --proof, "
                       f"--runs at most {MAX_PROOF_RUNS} (MAX_PROOF_RUNS).")
    p.add_argument("--f", metavar="'[f1, f2, ...]'", help="the right-hand side ẋ = f(x), one entry "
                   "per --var (polynomials and sin, cos, tan, exp, log, sqrt)")
    p.add_argument("--V", metavar="EXPR", help="the Lyapunov function candidate")
    p.add_argument("--var", action="append", metavar="NAME", help="a state variable, in the order "
                   "of --f (repeatable)")
    p.add_argument("--proof", metavar="ID", help="instead of --f/--V: a shipped proof's own loop and V (with "
                   "--gains): the set-point proofs by LaSalle's principle from their results, pfp-candidate by its "
                   "certified sublevel set on M (O22-sublevel)")
    p.add_argument("--gains", metavar="FILE", help="with --proof: the gain file")
    p.add_argument("--at", metavar="A,B,...", help="the equilibrium x* (default the origin)")
    p.add_argument("--width", type=float, default=1e-6, help="relative width of the bracket to reach "
                   "(default 1e-6)")
    p.add_argument("--max-cells", type=int, metavar="N", help="cell budget of each cover (default 400000)")
    p.add_argument("--runs", type=int, metavar="N", help="simulated starts inside and outside the "
                   "certified set (default 200, with --proof 20; 0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampled starts and the witness search")
    p.add_argument("--plot", metavar="FILE.png", help="draw the certified set, V̇ = 0, the witness and the runs "
                   "(two variables)")
    p.add_argument("--json", metavar="OUT", help="write the bracket and its evidence as JSON")
    p.set_defaults(run=cmd_roa)
    p = sub.add_parser("recheck", description="Example: lyapcert verify ecf-transform --gains "
                       "proofs/gains/ecf-transform.paper.toml --json out.json; lyapcert recheck out.json",
                       help="re-derive a saved result's verdicts offline, without any solver, from the "
                       "gain document it embeds")
    p.add_argument("result", metavar="RESULT.json")
    p.add_argument("--quick", action="store_true", help="check the digest, the structure and the certificates only; "
                   "do not rebuild the model and re-derive the verdicts")
    p.add_argument("--rerun", action="store_true", help="also re-run, with the solver and the simulations, what "
                   "cannot be re-derived offline, and compare the verdicts")
    p.set_defaults(run=cmd_recheck)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    interrupt.install()
    stdout = sys.stdout
    # what a command prints may hold text from its inputs (a gain set's name, a URDF's joint names): no control
    # character of it reaches the terminal
    sys.stdout = VisibleStream(stdout)
    try:
        if hasattr(args, "workers"):
            _check_execution(args)
        if hasattr(args, "no_cache"):
            _configure_cache(args)
        return args.run(args)
    except RecheckError as exc:
        print(f"lyapcert: recheck: {visible(exc)}", file=sys.stderr)  # one line, whatever a name holds
        return EXIT_USAGE
    except (InputError, IntegrationError, LyapcertError) as exc:
        print(f"lyapcert: error: {visible(exc)}", file=sys.stderr)
        return EXIT_USAGE if isinstance(exc, InputError) else EXIT_REFUTED
    except (KeyboardInterrupt, SystemError) as exc:
        # numba turns a KeyboardInterrupt raised inside compiled code into "SystemError: ... returned a result with
        # an exception set"; with the request recorded, that is the same Ctrl-C
        if isinstance(exc, SystemError) and not interrupt.requested():
            raise
        print("lyapcert: interrupted; workers shut down, no output file written", file=sys.stderr)
        for option in ("json", "junit", "out"):  # an older file there is not this run's result: say so
            path = getattr(args, option, None)
            if path and Path(path).exists():
                print(f"lyapcert: {path} is left as an earlier run wrote it; it is not this run's result",
                      file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `lyapcert list | head`: the reader left, which is not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), stdout.fileno())
        return EXIT_OK
    finally:
        sys.stdout = stdout


if __name__ == "__main__":
    sys.exit(main())
