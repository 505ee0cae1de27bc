"""Public checks of 04_tic_tac_toe: the game's rules and the tutorial's numbers.

These ship to students and run in their kernel with ``check("winner")``.
"""

from math import comb

import numpy as np
import pytest

from autograder.feedback import as_float, fail
from autograder.plugin import attach_figure

pytestmark = pytest.mark.timeout(60)

X, O, _ = 1, -1, 0  # noqa: E741 - the players as the lecture names them
EMPTY = (0,) * 9
N_GAMES = 100
P_DRAW = 1 / 192  # the greedy agent's draw probability against the random O; it never loses


def picture(board) -> str:
    """``X O · / · X · / · · O``: the board row by row, with its tuple."""
    marks = {1: "X", -1: "O", 0: "·"}
    rows = " / ".join(" ".join(marks.get(int(v), "?") for v in board[r:r + 3]) for r in (0, 3, 6))
    return f"the board {rows} {tuple(int(v) for v in board)}"


def as_int(value, function: str, case: str) -> int:
    number = as_float(value, function=function, case=case, what="an int")
    if number != round(number):
        raise fail(function, case, f"returned {number:g}, expected an integer")
    return int(round(number))


def as_moves(value, function: str, case: str) -> list[int]:
    if not isinstance(value, list | tuple | np.ndarray):
        raise fail(function, case, f"returned a {type(value).__name__}, expected a list of cells")
    return [as_int(v, function, case) for v in value]


WINNER_CASES = [
    ((X, X, X,
      O, O, _,
      _, _, _), X, "X has row 0"),
    ((X, O, X,
      X, O, _,
      _, O, _), O, "O has column 1"),
    ((X, O, _,
      O, X, _,
      _, _, X), X, "X has the diagonal 0-4-8"),
    ((X, X, O,
      X, O, _,
      O, _, _), O, "O has the anti-diagonal 2-4-6"),
    (EMPTY, 0, "nobody has a line yet"),
    ((X, O, X,
      X, O, O,
      O, X, X), 0, "a full board without a line: a draw"),
]


@pytest.mark.function("winner")
@pytest.mark.points(1)
def test_winner_rows_columns_diagonals(student):
    """Does winner find a row, a column and both diagonals, and 0 without a line?"""
    for board, expected, what in WINNER_CASES:
        case = f"{picture(board)} ({what})"
        got = as_int(student.winner(board), "winner", case)
        if got != expected:
            hint = " Likely mistake: a line is missing from the list." if got == 0 else ""
            raise fail("winner", case, f"expected {expected}, got {got}.{hint}")


LEGAL_CASES = [
    (EMPTY, list(range(9)), "the empty board"),
    ((X, _, _,
      _, O, _,
      _, _, X), [1, 2, 3, 5, 6, 7], "a game in progress"),
    ((X, X, X,
      O, O, _,
      _, _, _), [], "a board won by X: the game is over"),
    ((X, O, X,
      X, O, O,
      O, X, X), [], "a full board"),
]


@pytest.mark.function("legal_moves")
@pytest.mark.points(0.5)
def test_legal_moves_empty_cells_and_game_over(student):
    """Are the legal moves the empty cells in increasing order, and [] once the game is over?"""
    for board, expected, what in LEGAL_CASES:
        case = f"{picture(board)} ({what})"
        got = as_moves(student.legal_moves(board), "legal_moves", case)
        if got != expected:
            hint = ""
            if not expected and got:
                hint = " Likely mistake: a won board has no legal moves."
            elif sorted(got) == expected:
                hint = " Likely mistake: the cells are not in increasing order."
            raise fail("legal_moves", case, f"expected {expected}, got {got}.{hint}")


@pytest.mark.function("reachable_boards")
@pytest.mark.points(1)
def test_reachable_boards_count(student):
    """Are there 5478 reachable boards, the empty board and terminal boards included?"""
    case = "the empty board, X first"
    got = student.reachable_boards()
    if not isinstance(got, set | frozenset | list | tuple):
        raise fail("reachable_boards", case, f"returned a {type(got).__name__}, expected a set "
                   "of boards")
    boards = {tuple(int(v) for v in b) for b in got}
    if len(boards) != len(got):
        raise fail("reachable_boards", case, "returned the same board more than once")
    if EMPTY not in boards:
        raise fail("reachable_boards", case, "the empty board is missing")
    if len(boards) != 5478:
        hints = {4520: " Likely mistake: the terminal boards (won or full) are missing.",
                 6046: " Likely mistake: play continues after a win."}
        raise fail("reachable_boards", case, f"expected 5478 boards, got {len(boards)}."
                   f"{hints.get(len(boards), '')}")


@pytest.mark.function("value_iteration_vs_random")
@pytest.mark.points(1.5)
def test_value_iteration_vs_random_empty_board(student):
    """With γ = 1, is V(empty board) = 191/192 against the random opponent?"""
    case = "γ = 1, the empty board"
    V = student.value_iteration_vs_random()
    if not isinstance(V, dict):
        raise fail("value_iteration_vs_random", case, f"returned a {type(V).__name__}, "
                   "expected a dict board → V(board)")
    if EMPTY not in V:
        raise fail("value_iteration_vs_random", case, "the empty board (0,)*9 is not a key")
    got = as_float(V[EMPTY], function="value_iteration_vs_random", case=case)
    if not np.isclose(got, 191 / 192, atol=1e-6, rtol=0):
        hints = {0.0: "O plays perfectly (minimax) instead of at random",
                 0.536351: "O's reply is weighted 1/9 over all cells instead of 1/|legal|",
                 1.0: "O's win is rewarded +1 instead of −1"}
        hint = next((f" Likely mistake: {h}." for v, h in hints.items()
                     if abs(got - v) < 1e-6), "")
        raise fail("value_iteration_vs_random", case,
                   f"expected 191/192 = {191 / 192:.6f}, got {got:.6f}.{hint}")
    if len(V) < 2423:
        raise fail("value_iteration_vs_random", case, f"returned {len(V)} values, expected one "
                   "for each of the 2423 non-terminal boards with X to move")


def draws_allowed(n_games: int, p_draw: float, alpha: float) -> int:
    """The smallest k with P(Bin(n, p_draw) > k) ≤ alpha."""
    def tail(k):
        return sum(comb(n_games, j) * p_draw**j * (1 - p_draw) ** (n_games - j)
                   for j in range(k, n_games + 1))
    k = 0
    while tail(k + 1) > alpha:
        k += 1
    return k


@pytest.mark.function("greedy_move")
@pytest.mark.points(1)
def test_greedy_move_wins_against_random_opponent(student):
    """Playing greedily in your V, does X lose none of 100 games against the random O?

    The grader plays O, uniformly at random with its own generator, and asks greedy_move for
    X's moves, in V from your value_iteration_vs_random (γ = 1); first, on a board with one
    empty cell, where no V is needed. Every greedy policy in the
    true V wins with probability 191/192, draws with 1/192 and never loses, so any loss fails.
    The draws D ~ Bin(100, 1/192): the test allows 4, and P(D ≥ 5) = 1.9e-4 ≤ 0.1% is its
    false-fail rate.
    """
    last = (X, O, X,
            X, O, O,
            O, X, _)
    case = f"{picture(last)}, one empty cell, V = {{}}"
    move = as_int(student.greedy_move({}, last), "greedy_move", case)
    if move != 8:
        raise fail("greedy_move", case, f"returned {move}, expected 8, the only legal move")
    V = student.keep("value_iteration_vs_random")()
    rng = np.random.default_rng(2024)
    allowed = draws_allowed(N_GAMES, P_DRAW, 1e-3)
    wins = draws = 0
    for game in range(N_GAMES):
        board = list(EMPTY)
        while True:
            case = f"game {game + 1} against the random O, {picture(board)}"
            move = as_int(student.greedy_move(V, tuple(board)), "greedy_move", case)
            if not 0 <= move < 9 or board[move] != 0:
                raise fail("greedy_move", case, f"returned {move}, which is not an empty cell")
            board[move] = X
            if any(board[i] == board[j] == board[k] == X for i, j, k in LINES):
                wins += 1
                break
            empty = [c for c in range(9) if board[c] == 0]
            if not empty:
                draws += 1
                break
            board[int(rng.choice(empty))] = O
            if any(board[i] == board[j] == board[k] == O for i, j, k in LINES):
                attach_figure(kind="policy", title=f"game {game + 1}: the board when X lost",
                              student=np.reshape(board, (3, 3)), student_label="O has a line",
                              arrows={str(X): "X", str(O): "O", str(_): ""},
                              row_labels=["", "", ""], col_labels=["", "", ""])
                raise fail("greedy_move", f"game {game + 1} against the random O (V from your "
                           "value_iteration_vs_random, γ = 1)", f"X lost: {picture(board)}. "
                           "A greedy agent never loses against the random opponent")
    if draws > allowed:
        raise fail("greedy_move", f"{N_GAMES} games against the random O (V from your "
                   "value_iteration_vs_random, γ = 1)",
                   f"X won {wins} and drew {draws}; the greedy agent wins 191/192 ≈ 99.5% of "
                   f"the games, and more than {allowed} draws in {N_GAMES} happen with "
                   "probability below 0.1%")


LINES = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6)]

MINIMAX_CASES = [
    (EMPTY, 0, "the empty board: perfect play is a draw"),
    ((X, X, _,
      O, O, _,
      _, _, _), 1, "X to move wins at once"),
    ((X, X, _,
      O, O, _,
      X, _, _), -1, "O to move wins at once, with 5"),
]


@pytest.mark.function("minimax_value")
@pytest.mark.points(1)
def test_minimax_value_empty_board_is_a_draw(student):
    """Is the empty board a draw under perfect play (value 0), and a won position ±1?"""
    for board, expected, what in MINIMAX_CASES:
        case = f"{picture(board)} ({what})"
        got = as_int(student.minimax_value(board), "minimax_value", case)
        if got != expected:
            hint = (" Likely mistake: the player to move is X when the counts of X and O are "
                    "equal, O otherwise; O minimises" if expected == -1 and got == 1 else "")
            raise fail("minimax_value", case, f"expected {expected}, got {got}.{hint}")
