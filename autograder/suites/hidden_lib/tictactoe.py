"""The grader's own exact tic-tac-toe, for the expected values of 04's hidden tests.

A board is a tuple of 9 ints, index 3·row + col: 1 is X (the agent, who moves first), −1 is
O, 0 is empty. The game from X's side (the contract's 04 section): after X plays a on s, the
episode ends if s ⊕ a is won or full; otherwise O picks uniformly among the legal moves of
s ⊕ a. The reward is +1 when X wins, −1 when O wins, 0 otherwise, and one time step is one X
move with O's reply, so Q(s, a) = Σ_s' p(s' | s, a) (r + γ V(s')) with V = 0 after the end.

Values are computed exactly with fractions (γ is read as the fraction its decimal spells), so
the suites compare submissions with the true numbers, not with another float computation.
Everything here is cached: the suites call it many times.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from functools import cache
from math import comb

import numpy as np

from autograder.feedback import as_float, fail

Board = tuple[int, ...]

EMPTY: Board = (0,) * 9
ROWS = ((0, 1, 2), (3, 4, 5), (6, 7, 8))
COLUMNS = ((0, 3, 6), (1, 4, 7), (2, 5, 8))
DIAGONAL, ANTI_DIAGONAL = (0, 4, 8), (2, 4, 6)
LINES = (*ROWS, *COLUMNS, DIAGONAL, ANTI_DIAGONAL)
LINE_NAMES = {**{line: f"row {r}" for r, line in enumerate(ROWS)},
              **{line: f"column {c}" for c, line in enumerate(COLUMNS)},
              DIAGONAL: "the diagonal 0-4-8", ANTI_DIAGONAL: "the anti-diagonal 2-4-6"}


def winner(board: Board, lines=LINES) -> int:
    for i, j, k in lines:
        if board[i] != 0 and board[i] == board[j] == board[k]:
            return board[i]
    return 0


def is_over(board: Board) -> bool:
    return winner(board) != 0 or all(board)


def legal_moves(board: Board) -> list[int]:
    return [] if is_over(board) else [i for i in range(9) if board[i] == 0]


def to_move(board: Board) -> int:
    """Whose turn it is: X (1) when the counts are equal, else O (−1)."""
    return 1 if sum(board) == 0 else -1


def play(board: Board, cell: int, player: int) -> Board:
    return board[:cell] + (player,) + board[cell + 1:]


def picture(board) -> str:
    """``X O · / · X · / · · O``: a board as the lecture draws it, row by row."""
    marks = {1: "X", -1: "O", 0: "·"}
    return " / ".join(" ".join(marks.get(int(v), "?") for v in board[r:r + 3])
                      for r in (0, 3, 6))


def describe(board) -> str:
    return f"the board {picture(board)} {tuple(int(v) for v in board)}"


# ----------------------------------------------------------------------------------------
# Reachable boards, and the sets the classic mistakes give.


@cache
def reachable(stop_at_win: bool = True, keep_terminal: bool = True,
              first: int = 1) -> frozenset[Board]:
    """Boards reachable from the empty board; the flags give the mistaken variants."""
    seen: set[Board] = set()
    stack = [EMPTY]
    while stack:
        board = stack.pop()
        if board in seen:
            continue
        seen.add(board)
        if all(board) or (stop_at_win and winner(board) != 0):
            continue
        player = first if sum(1 for v in board if v) % 2 == 0 else -first
        stack.extend(play(board, a, player) for a in range(9) if board[a] == 0)
    if not keep_terminal:
        seen = {b for b in seen if not is_over(b)}
    return frozenset(seen)


@cache
def x_to_move_boards() -> tuple[Board, ...]:
    """The 2423 non-terminal reachable boards with X to move, in a fixed order."""
    return tuple(sorted(b for b in reachable() if not is_over(b) and to_move(b) == 1))


# ----------------------------------------------------------------------------------------
# Value iteration against the random opponent, exactly.


def _exact(gamma) -> Fraction:
    return Fraction(str(gamma)) if isinstance(gamma, float) else Fraction(gamma)


def outcomes(board: Board, a: int, opponent: str = "random"):
    """[(probability, reward, next board or None)] after X plays a on board.

    ``opponent``: "random" (the contract's), or a classic mistake: "nine" (O weighs all 9
    cells, occupied ones included, 1/9 each, and skips the occupied ones).
    """
    after = play(board, a, 1)
    if winner(after) == 1:
        return [(Fraction(1), 1, None)]
    if all(after):
        return [(Fraction(1), 0, None)]
    replies = legal_moves(after)
    weight = Fraction(1, 9) if opponent == "nine" else Fraction(1, len(replies))
    result = []
    for o in replies:
        nxt = play(after, o, -1)
        if winner(nxt) == -1:
            result.append((weight, -1, None))
        elif all(nxt):
            result.append((weight, 0, None))
        else:
            result.append((weight, 0, nxt))
    return result


@cache
def values_vs_random(gamma=1, opponent: str = "random", o_win: int = -1,
                     gamma_on_reward: bool = False) -> dict[Board, Fraction]:
    """V(s) for every non-terminal board with X to move: the value of perfect X play.

    The flags give the classic mistakes: ``opponent="minimax"`` (a perfect O instead of the
    random one), ``opponent="nine"`` (weights 1/9 over all cells), ``o_win=+1`` (O's win
    rewarded with the wrong sign), ``gamma_on_reward`` (γ(r + V(s')) instead of r + γV(s')).
    """
    g = _exact(gamma)
    memo: dict[Board, Fraction] = {}

    def value(board: Board) -> Fraction:
        if board not in memo:
            memo[board] = max(q(board, a) for a in legal_moves(board))
        return memo[board]

    def q(board: Board, a: int) -> Fraction:
        if opponent == "minimax":
            after = play(board, a, 1)
            if winner(after) == 1:
                return Fraction(1)
            if all(after):
                return Fraction(0)
            best = None
            for o in legal_moves(after):
                nxt = play(after, o, -1)
                r = o_win if winner(nxt) == -1 else 0
                v = Fraction(r) + (g * value(nxt) if not is_over(nxt) else 0)
                best = v if best is None else min(best, v)
            return best
        total = Fraction(0)
        for p, r, nxt in outcomes(board, a, opponent):
            r = o_win if r == -1 else r
            future = value(nxt) if nxt is not None else 0
            total += p * (g * (r + future) if gamma_on_reward else r + g * future)
        return total

    for board in x_to_move_boards():
        value(board)
    return {b: memo[b] for b in x_to_move_boards()}


def q_values(board: Board, gamma=1) -> dict[int, Fraction]:
    """Q(s, a) for each legal X move, from the exact values against the random O."""
    V = values_vs_random(gamma)
    g = _exact(gamma)
    return {a: sum((p * (r + (g * V[nxt] if nxt is not None else 0))
                    for p, r, nxt in outcomes(board, a)), Fraction(0))
            for a in legal_moves(board)}


def successor_values(board: Board, gamma=1) -> dict[Board, float]:
    """The exact V, as floats, on ``board`` and on every board one X move and O's reply lead to.

    That is all a greedy move needs; handing it over instead of all 2423 values keeps each
    call small.
    """
    V = values_vs_random(gamma)
    table = {board: float(V[board])}
    for a in legal_moves(board):
        for _, _, nxt in outcomes(board, a):
            if nxt is not None:
                table[nxt] = float(V[nxt])
    return table


def policy_outcomes(move_of: Callable[[Board], int]) -> tuple[Fraction, Fraction, Fraction]:
    """(P(win), P(draw), P(loss)) of X's policy ``move_of`` against the random O, exactly.

    ``move_of`` is asked once for each board the policy can reach (with X to move).
    """
    memo: dict[Board, tuple[Fraction, Fraction, Fraction]] = {}

    def probs(board: Board):
        if board not in memo:
            win = draw = loss = Fraction(0)
            for p, r, nxt in outcomes(board, move_of(board)):
                if nxt is None:
                    win, draw, loss = (win + p * (r == 1), draw + p * (r == 0),
                                       loss + p * (r == -1))
                else:
                    w, d, lo = probs(nxt)
                    win, draw, loss = win + p * w, draw + p * d, loss + p * lo
            memo[board] = (win, draw, loss)
        return memo[board]

    return probs(EMPTY)


# ----------------------------------------------------------------------------------------
# Minimax: the game value with perfect play by both sides.


@cache
def minimax(board: Board, mistake: str = "") -> int:
    """The game value from X's side; ``mistake``: "max" (max everywhere), "x_moves" (X always
    to move), "swapped" (the wrong player to move)."""
    w = winner(board)
    if w != 0 or all(board):
        return w
    player = to_move(board)
    if mistake == "x_moves":
        player = 1
    elif mistake == "swapped":
        player = -player
    values = [minimax(play(board, a, player), mistake) for a in range(9) if board[a] == 0]
    if mistake == "max":
        return max(values)
    return max(values) if player == 1 else min(values)


# ----------------------------------------------------------------------------------------
# The played games' statistic.


def binomial_tail(n: int, p: float, k: int) -> float:
    """P(Bin(n, p) ≥ k)."""
    return sum(comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k, n + 1))


def draws_allowed(n_games: int, p_draw: float, alpha: float) -> int:
    """The smallest k with P(Bin(n, p_draw) > k) ≤ alpha: more than k draws fail the test."""
    k = 0
    while binomial_tail(n_games, p_draw, k + 1) > alpha:
        k += 1
    return k


# ----------------------------------------------------------------------------------------
# What the tests share.


def sample_boards(seed: int, count: int, keep=lambda board: True) -> list[tuple]:
    """``count`` reachable boards, drawn without replacement in a fixed order."""
    boards = sorted(b for b in reachable() if keep(b))
    rng = np.random.default_rng(seed)
    picks = rng.choice(len(boards), size=min(count, len(boards)), replace=False)
    return [boards[i] for i in sorted(picks)]


def as_int(value, function: str, case: str) -> int:
    number = as_float(value, function=function, case=case, what="an int")
    if number != round(number):
        raise fail(function, case, f"returned {number:g}, expected an integer")
    return int(round(number))
