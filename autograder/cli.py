"""The ``autograder`` command line. Thin: it parses arguments and calls the rooms."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from autograder.notebook import ASSIGNMENTS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="autograder", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    grade = commands.add_parser("grade", help="grade one submission: a notebook or a folder")
    grade.add_argument("path", type=Path)
    grade.add_argument("--assignment", choices=ASSIGNMENTS)
    grade.add_argument("--select", metavar="FUNCTION",
                       help="grade only the tests of this function (matched exactly)")
    grade.add_argument("--format", default="text",
                       choices=("gradescope", "junit", "github", "html", "text"),
                       help="html: one self-contained page with the figures (use --out)")
    grade.add_argument("--out", type=Path, help="write the report here instead of stdout")
    grade.add_argument("--isolation", default="auto", choices=("auto", "bwrap", "user", "none"),
                       help="bubblewrap where it works, else (as root) the unprivileged user "
                       "nobody, else none (auto); or one of them")
    grade.add_argument("--notebook-timeout", type=float, default=300.0,
                       help="seconds all of a notebook's cells may take")
    grade.add_argument("--cell-timeout", type=float, default=60.0,
                       help="seconds one cell may take")
    grade.add_argument("--memory-mb", type=int,
                       help="the worker's memory cap (default: the assignment's, 2048 MiB "
                       "for the tabular ones)")

    klass = commands.add_parser(
        "grade-class", help="grade SUBMISSIONS/<student>/...: a result file each, grades.csv")
    klass.add_argument("submissions", type=Path)
    klass.add_argument("--out", type=Path, required=True, help="the results folder")
    klass.add_argument("--jobs", type=int, default=1, help="students graded at once")
    klass.add_argument("--shard", metavar="K/N", help="grade only the K-th of N stable slices")
    klass.add_argument("--isolation", default="auto", choices=("auto", "bwrap", "user", "none"))
    klass.add_argument("--select", metavar="FUNCTION",
                       help="grade only the tests of this function (matched exactly)")
    klass.add_argument("--html", action="store_true",
                       help="also write RESULTS/<student>.html, the report to hand back")

    merge = commands.add_parser("merge", help="combine shards' results into one grades.csv")
    merge.add_argument("results", type=Path, nargs="+", help="the shards' results folders")
    merge.add_argument("--out", type=Path, required=True)

    course = commands.add_parser(
        "nbgrader-course", help="lay out an nbgrader course (nbgrader_config.py, source/<id>/)")
    course.add_argument("dir", type=Path)
    course.add_argument("--assignment", action="append", choices=ASSIGNMENTS,
                        help="only this assignment (repeatable; default: every solved one)")
    course.add_argument("--db-url", help="the gradebook, such as postgresql://user:password@"
                        "host/db (default: sqlite, gradebook.db inside the course)")
    course.add_argument("--isolation", default="auto", choices=("auto", "bwrap", "user", "none"))

    bundle = commands.add_parser(
        "gradescope-bundle", help="write a Gradescope autograder zip (setup.sh, run_autograder)")
    bundle.add_argument("out", type=Path, help="the .zip to write")
    bundle.add_argument("--assignment", choices=ASSIGNMENTS,
                        help="grade only this assignment's notebook (one Gradescope assignment "
                        "each); default: whichever notebooks are handed in")

    release = commands.add_parser(
        "release", help="write the student repository: no solutions, no hidden suites")
    release.add_argument("out", type=Path, help="the folder to write (new, or empty)")

    generate = commands.add_parser(
        "generate", help="regenerate assignments/ from solutions/ with nbgrader")
    generate.add_argument("--check", action="store_true",
                          help="only report student notebooks that drifted; write nothing")

    commands.add_parser("points", help="print the points of every graded function")

    demo = commands.add_parser(
        "demo", help="grade every solution and student notebook and print a score table")
    demo.add_argument("--isolation", default="auto", choices=("auto", "bwrap", "user", "none"))

    args = parser.parse_args(argv)
    handlers = {"grade": _grade, "grade-class": _grade_class, "merge": _merge,
                "generate": _generate, "points": _points, "demo": _demo,
                "nbgrader-course": _nbgrader_course, "gradescope-bundle": _gradescope_bundle,
                "release": _release}
    return handlers[args.command](args)


def _grade(args: argparse.Namespace) -> int:
    from autograder.grading import GradingError, Options, grade
    from autograder.reports import render

    options = Options(assignment=args.assignment, select=args.select, isolation=args.isolation,
                      notebook_timeout=args.notebook_timeout, cell_timeout=args.cell_timeout,
                      memory_mb=args.memory_mb)
    try:
        result = grade(args.path, options)
    except GradingError as error:
        print(f"autograder: {error}", file=sys.stderr)
        return 2
    report = render(result, args.format)
    if args.out:
        args.out.write_text(report + "\n", encoding="utf-8")
        print(f"{result.submission}: {result.score:g} / {result.max_score:g} → {args.out}")
    else:
        print(report)
    if result.errors:
        for error in result.errors:
            print(f"autograder: {error}", file=sys.stderr)
        return 2
    return 0


def _grade_class(args: argparse.Namespace) -> int:
    from autograder.classroom import grade_class, parse_shard
    from autograder.grading import Options

    if not args.submissions.is_dir():
        print(f"autograder: {args.submissions} is not a folder of student folders",
              file=sys.stderr)
        return 2
    try:
        shard = parse_shard(args.shard) if args.shard else None
    except ValueError as error:
        print(f"autograder: {error}", file=sys.stderr)
        return 2
    graded = grade_class(args.submissions, args.out, jobs=args.jobs, shard=shard,
                         options=Options(isolation=args.isolation, select=args.select),
                         html=args.html)
    print(f"graded {len(graded)} students; grades in {args.out / 'grades.csv'}")
    return 0


def _merge(args: argparse.Namespace) -> int:
    from autograder.classroom import merge

    print(f"merged into {merge(args.results, args.out)}")
    return 0


def _nbgrader_course(args: argparse.Namespace) -> int:
    from autograder.course import CourseError
    from autograder.grading import Options
    from autograder.nbgrader_course import build_course

    try:
        written = build_course(args.dir, args.assignment, db_url=args.db_url,
                               options=Options(isolation=args.isolation))
    except CourseError as error:
        print(f"autograder: {error}", file=sys.stderr)
        return 2
    print(f"nbgrader course in {args.dir}: {', '.join(written)}\n"
          f"next: cd {args.dir} && nbgrader generate_assignment {written[0]}")
    return 0


def _gradescope_bundle(args: argparse.Namespace) -> int:
    from autograder.gradescope_bundle import write_bundle

    print(f"Gradescope autograder: {write_bundle(args.out, args.assignment)}")
    return 0


def _release(args: argparse.Namespace) -> int:
    from autograder.release import ReleaseError, write_release

    try:
        out = write_release(args.out)
    except ReleaseError as error:
        print(f"autograder: {error}", file=sys.stderr)
        return 2
    print(f"student repository in {out}")
    return 0


def _generate(args: argparse.Namespace) -> int:
    from autograder.course import generate_all

    changed = generate_all(check=args.check)
    if args.check:
        if changed:
            print("out of date: " + ", ".join(changed) + " (run `autograder generate`)")
            return 1
        print("student notebooks are up to date")
        return 0
    print("generated: " + (", ".join(changed) if changed else "nothing to generate"))
    return 0


def _points(args: argparse.Namespace) -> int:
    from autograder.points import markdown_table

    print(markdown_table())
    return 0


def _demo(args: argparse.Namespace) -> int:
    from autograder.demo import run_demo

    return run_demo(isolation=args.isolation)


if __name__ == "__main__":
    sys.exit(main())
