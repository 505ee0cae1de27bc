"""Hidden tests of the rules: winner, legal_moves, reachable_boards."""

import numpy as np
import pytest

from autograder.feedback import fail
from autograder.suites.hidden_lib import tictactoe as ttt
from autograder.suites.hidden_lib.tictactoe import as_int, sample_boards

pytestmark = pytest.mark.timeout(30)


def line_boards() -> list[tuple[tuple, int, str]]:
    """For each of the 8 lines and each player, a reachable board won on that line only."""
    cases = []
    for line in ttt.LINES:
        for player in (1, -1):
            won = [b for b in sorted(ttt.reachable())
                   if ttt.winner(b) == player and all(b[i] == player for i in line)
                   and sum(all(b[i] == player for i in other) for other in ttt.LINES) == 1]
            cases.append((won[len(won) // 2], player,
                          f"{'X' if player == 1 else 'O'} has {ttt.LINE_NAMES[line]}"))
    return cases


@pytest.mark.function("winner")
@pytest.mark.points(0.5)
def test_winner_every_line_both_players(student, each):
    """Is each of the 3 rows, 3 columns and 2 diagonals a win, for X and for O?"""

    def check(item):
        board, expected, what = item
        case = f"{ttt.describe(board)} ({what})"
        got = as_int(student.winner(board), "winner", case)
        if got != expected:
            hint = (" Likely mistake: this line is missing from the list of lines" if got == 0
                    else " Likely mistake: the players are swapped" if got == -expected else "")
            raise fail("winner", case, f"expected {expected}, got {got}.{hint}")

    each(line_boards(), check)


@pytest.mark.function("winner")
@pytest.mark.points(0.5)
def test_winner_many_reachable_boards(student, each):
    """Is the winner right on 100 reachable boards: games in progress, wins, draws?"""
    boards = sample_boards(41, 100)

    def check(board):
        case = ttt.describe(board)
        got = as_int(student.winner(board), "winner", case)
        if got != ttt.winner(board):
            raise fail("winner", case, f"expected {ttt.winner(board)}, got {got}")

    each(boards, check)


@pytest.mark.function("legal_moves")
@pytest.mark.points(1.5)
def test_legal_moves_many_reachable_boards(student, each):
    """On 100 reachable boards (30 of them won or full), are the moves the sorted empty cells?"""
    boards = (sample_boards(42, 70, lambda b: not ttt.is_over(b))
              + sample_boards(43, 30, ttt.is_over))

    def check(board):
        case = ttt.describe(board) + (" (the game is over)" if ttt.is_over(board) else "")
        got = student.legal_moves(board)
        if not isinstance(got, list | tuple | np.ndarray):
            raise fail("legal_moves", case, f"returned a {type(got).__name__}, expected a list")
        got = [as_int(v, "legal_moves", case) for v in got]
        expected = ttt.legal_moves(board)
        if got != expected:
            empty = [c for c in range(9) if board[c] == 0]
            hint = ""
            if not expected and got == empty:
                hint = " Likely mistake: a won board still has moves; the game is over"
            elif sorted(got) == expected:
                hint = " Likely mistake: the cells are not in increasing order"
            elif set(got) > set(expected):
                hint = " Likely mistake: occupied cells are included"
            raise fail("legal_moves", case, f"expected {expected}, got {got}.{hint}")

    each(boards, check)


@pytest.mark.function("reachable_boards")
@pytest.mark.points(2)
def test_reachable_boards_exact_set(student):
    """Is the set exactly the boards of legal games, X first, stopping at a win or a full board?"""
    case = "the empty board, X first"
    got = student.reachable_boards()
    if not isinstance(got, set | frozenset | list | tuple):
        raise fail("reachable_boards", case, f"returned a {type(got).__name__}, expected a set "
                   "of boards")
    boards = set()
    for b in got:
        if not isinstance(b, tuple | list | np.ndarray) or len(b) != 9:
            raise fail("reachable_boards", case, f"returned {b!r} among the boards, expected "
                       "tuples of 9 ints")
        boards.add(tuple(int(v) for v in b))
    if len(boards) != len(got):
        raise fail("reachable_boards", case, "returned the same board more than once")
    expected = ttt.reachable()
    if boards == expected:
        return
    mistakes = [
        ("play continues after a win", ttt.reachable(stop_at_win=False)),
        ("the terminal boards (won or full) are missing", ttt.reachable(keep_terminal=False)),
        ("O moves first; X (1) moves first", ttt.reachable(first=-1)),
    ]
    hint = next((f" Likely mistake: {what}." for what, wrong in mistakes if boards == wrong), "")
    missing, extra = sorted(expected - boards), sorted(boards - expected)
    parts = [f"expected {len(expected)} boards, got {len(boards)}"]
    if missing:
        parts.append(f"{len(missing)} missing, e.g. {ttt.describe(missing[len(missing) // 2])}")
    if extra:
        parts.append(f"{len(extra)} that legal play never reaches, e.g. "
                     f"{ttt.describe(extra[len(extra) // 2])}")
    raise fail("reachable_boards", case, "; ".join(parts) + "." + hint)
