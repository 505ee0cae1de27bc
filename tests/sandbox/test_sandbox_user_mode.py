"""The fallback without bubblewrap, as root: the worker runs as the unprivileged user nobody."""

from pathlib import Path

import pytest
from helpers import make_notebook

from autograder.sandbox import Isolation, unprivileged_user_works
from autograder.submission import Submission

needs_user_mode = pytest.mark.skipif(
    not unprivileged_user_works(),
    reason="the user nobody cannot run this Python here (not root, or the interpreter lives "
           "in a private folder such as /root); Gradescope's system Python can")

PROBE = """
import os
def probe(secret, target):
    try:
        open(secret).read()
        read = True
    except OSError:
        read = False
    try:
        open(target, "w").write("x")
        wrote = True
    except OSError:
        wrote = False
    return os.getuid(), read, wrote
"""


@needs_user_mode
def test_the_worker_is_nobody_and_hidden_files_are_locked(tmp_path: Path):
    """Does the worker run as uid 65534, unable to read hidden files or write the grader's?"""
    secret = Path("/var/tmp") / f"secret-{tmp_path.name}"
    secret.mkdir(exist_ok=True)
    (secret / "answers.txt").write_text("42")
    target = Path("/var/tmp") / f"target-{tmp_path.name}.txt"
    try:
        submission = Submission(make_notebook(tmp_path / "probe.ipynb", [PROBE]),
                                isolation=Isolation("user", hide=(str(secret),)))
        try:
            uid, read, wrote = submission.call("probe", (str(secret / "answers.txt"),
                                                         str(target)))
        finally:
            submission.close()
        assert (uid, read) == (65534, False)
        assert not wrote or not target.exists() or target.stat().st_uid == 65534
    finally:
        for path in secret.iterdir():
            path.unlink()
        secret.rmdir()
        target.unlink(missing_ok=True)


def test_a_sandboxed_command_runs_as_nobody_with_hidden_files_locked(tmp_path: Path):
    """As root, does the user mode run a command as uid 65534, unable to read what is hidden?"""
    import os
    import time

    from autograder.sandbox import Limits, Sandboxed

    if os.geteuid() != 0:
        pytest.skip("the user mode drops privileges, which only root can")
    secret = Path("/var/tmp") / f"locked-{tmp_path.name}"
    secret.mkdir()
    (secret / "answers.txt").write_text("42")
    os.chmod(secret, 0o755)
    (secret / "answers.txt").chmod(0o644)
    try:
        script = f"id -u; cat {secret}/answers.txt 2>/dev/null || echo denied"
        box = Sandboxed(["/bin/sh", "-c", script], limits=Limits(),
                        isolation=Isolation("user", hide=(str(secret),)))
        box.process.wait(timeout=30)
        time.sleep(0.2)
        box.close()
        assert box.output.text().split() == ["65534", "denied"]
    finally:
        (secret / "answers.txt").unlink()
        secret.rmdir()
