"""Hidden tests of value iteration against the random O, the greedy policy, and minimax."""

import numpy as np
import pytest

from autograder.feedback import Mistake, as_float, expect_close, fail
from autograder.suites.hidden_lib import tictactoe as ttt
from autograder.suites.hidden_lib.tictactoe import as_int, sample_boards

pytestmark = pytest.mark.timeout(60)

STATES = ttt.x_to_move_boards()


def board_label(where: tuple) -> str:
    return ttt.describe(STATES[where[0]])


def values_on_states(V, case: str) -> np.ndarray:
    """The submission's V on the 2423 non-terminal boards with X to move, in STATES' order."""
    if not isinstance(V, dict):
        raise fail("value_iteration_vs_random", case, f"returned a {type(V).__name__}, "
                   "expected a dict board → V(board)")
    missing = [b for b in STATES if b not in V]
    if missing:
        raise fail("value_iteration_vs_random", case, f"{len(missing)} of the 2423 non-terminal "
                   f"boards with X to move are not keys, e.g. {ttt.describe(missing[0])}")
    return np.array([as_float(V[b], function="value_iteration_vs_random", case=case,
                              what="V(board), a number") for b in STATES])


def exact(gamma, **mistake) -> np.ndarray:
    V = ttt.values_vs_random(gamma, **mistake)
    return np.array([float(V[b]) for b in STATES])


def check_values(got, gamma, case: str) -> None:
    expected = exact(gamma)
    if np.allclose(got, expected, atol=1e-6, rtol=0):  # float32 values pass too
        return
    mistakes = [
        Mistake("O plays perfectly (minimax); the opponent here is the random O",
                exact(gamma, opponent="minimax")),
        Mistake("O's reply is weighted 1/9 over all cells; it is uniform over the legal moves, "
                "1/|legal(s ⊕ a)|", exact(gamma, opponent="nine")),
        Mistake("O's win is rewarded +1; it is −1 for the agent X", exact(gamma, o_win=1)),
        Mistake("γ multiplies the reward too: it is r + γ V(s'), not γ (r + V(s'))",
                exact(gamma, gamma_on_reward=True)),
        Mistake("γ is ignored (this is V for γ = 1)", exact(1)),
    ]
    expect_close(got, expected, function="value_iteration_vs_random", case=case, atol=1e-6,
                 rtol=0, what="V(board) on the 2423 non-terminal boards with X to move",
                 mistakes=mistakes[:-1] if gamma == 1 else mistakes, labels=board_label)


@pytest.mark.function("value_iteration_vs_random")
@pytest.mark.points(2)
def test_value_iteration_vs_random_exact_values(student):
    """With γ = 1, is V right on all 2423 non-terminal boards with X to move?"""
    case = "γ = 1 against the random O"
    check_values(values_on_states(student.value_iteration_vs_random(), case), 1, case)


@pytest.mark.function("value_iteration_vs_random")
@pytest.mark.points(0.5)
@pytest.mark.parametrize("gamma", [0.9, 0.5])
def test_value_iteration_vs_random_discounted(student, gamma):
    """With γ < 1, is V(s) = max_a Σ p (r + γ V(s')) on every board, one step per X move?"""
    case = f"γ = {gamma} against the random O"
    check_values(values_on_states(student.value_iteration_vs_random(gamma=gamma), case),
                 gamma, case)


@pytest.mark.function("value_iteration_vs_random")
@pytest.mark.points(0.5)
def test_value_iteration_vs_random_eps_keyword(student):
    """Given eps = 1e-6 (by keyword, and γ by position), are the values right within 1e-6?"""
    case = "γ = 1 (positional), eps = 1e-6 against the random O"
    got = values_on_states(student.value_iteration_vs_random(1.0, eps=1e-6), case)
    expect_close(got, exact(1), function="value_iteration_vs_random", case=case, atol=1e-6,
                 rtol=0, what="V(board) on the 2423 non-terminal boards with X to move",
                 labels=board_label)


def check_greedy(student, board, gamma, move=None) -> int:
    """Ask greedy_move on ``board`` with the exact V near it; fail unless it is a maximiser."""
    V = ttt.successor_values(board, gamma)
    case = f"{ttt.describe(board)}, γ = {gamma}, V exact"
    if move is None:
        move = as_int(student.greedy_move(V, board, gamma=gamma), "greedy_move", case)
    q = ttt.q_values(board, gamma)
    if move not in q:
        raise fail("greedy_move", case, f"returned {move}, which is not a legal move "
                   f"{ttt.legal_moves(board)}")
    best = max(q.values())
    if float(q[move]) < float(best) - 1e-9:
        maximisers = sorted(a for a, v in q.items() if v == best)
        immediate = {a: 1 if ttt.winner(ttt.play(board, a, 1)) == 1 else 0 for a in q}
        hint = ""
        if immediate[move] == max(immediate.values()) and immediate[move] == 0:
            hint = (" Likely mistake: the move maximises the immediate reward only; add "
                    "γ V(s') of the board after O's reply")
        raise fail("greedy_move", case, f"returned {move}, whose expected value is "
                   f"{float(q[move]):.6f}; the best is {float(best):.6f}, with "
                   f"{' or '.join(map(str, maximisers))}.{hint}")
    return move


@pytest.mark.function("greedy_move")
@pytest.mark.points(1.5)
def test_greedy_move_policy_never_loses_exactly(student):
    """Does the greedy policy in the exact V win 191/192 of the games and lose none, exactly?

    The grader asks greedy_move once on every board its policy can reach against the random O
    (with the exact V of the boards it can lead to), checks that each move is a maximiser, and
    computes the policy's exact win and loss probabilities from the game's model.
    """
    moves = {}

    def move_of(board):
        if board not in moves:
            moves[board] = check_greedy(student, board, 1)
        return moves[board]

    win, draw, loss = ttt.policy_outcomes(move_of)
    if loss != 0 or win != ttt.values_vs_random(1)[ttt.EMPTY]:
        raise fail("greedy_move", "the policy against the random O, γ = 1",
                   f"wins with probability {float(win):.6f} and loses with {float(loss):.6f}; "
                   "expected 191/192 and 0")


@pytest.mark.function("greedy_move")
@pytest.mark.points(1.5)
def test_greedy_move_maximiser_on_many_boards(student, each):
    """On 120 boards (γ = 1) and 60 more (γ = 0.9), is the move a maximiser of r + γ V(s')?"""
    keep = lambda b: not ttt.is_over(b) and ttt.to_move(b) == 1  # noqa: E731
    cases = ([(b, 1) for b in sample_boards(44, 120, keep)]
             + [(b, 0.9) for b in sample_boards(45, 60, keep)])
    each(cases, lambda item: check_greedy(student, *item))


@pytest.mark.function("minimax_value")
@pytest.mark.points(3)
def test_minimax_value_many_positions(student, each):
    """On 150 reachable boards, X or O to move, and 30 finished ones, is the game value right?"""
    boards = (sample_boards(46, 150, lambda b: not ttt.is_over(b))
              + sample_boards(47, 30, ttt.is_over))
    # The boards close to the start, where perfect play matters most.
    boards = sorted(set(boards) | {b for b in ttt.reachable() if sum(map(abs, b)) <= 1})

    def check(board):
        side = "X" if ttt.to_move(board) == 1 else "O"
        case = ttt.describe(board) + (" (finished)" if ttt.is_over(board)
                                      else f" ({side} to move)")
        got = as_int(student.minimax_value(board), "minimax_value", case)
        expected = ttt.minimax(board)
        if got != expected:
            mistakes = [("O maximises too; O minimises X's value", ttt.minimax(board, "max")),
                        ("the wrong player is to move: X moves when the counts of X and O are "
                         "equal, O otherwise", ttt.minimax(board, "swapped")),
                        ("X is always to move; O moves when X has one more mark",
                         ttt.minimax(board, "x_moves"))]
            hint = next((f" Likely mistake: {what}." for what, v in mistakes if v == got), "")
            raise fail("minimax_value", case, f"expected {expected}, got {got}.{hint}")

    each(boards, check)
