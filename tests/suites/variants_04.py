"""Alternative implementations of assignment 04's graded functions, for testing the suites.

Each variant is the source of one notebook cell, pasted at the end of a copy of the solution
notebook so that its definition overrides the reference one; the copy is graded on the
variant's function only (``--select``):

- a ``correct`` variant differs from the reference only in a legitimate way (other board
  encodings inside, recursion with a memo instead of sweeps, other tie-breaking, tuples instead
  of lists) and must keep full marks on its function;
- a wrong variant makes one classic mistake, written in ``mistake``, and must lose marks.

Every cell defines exactly one graded function, with its helpers nested or private; it may use
the notebook's given helpers (``play``, ``to_move``) and the other graded functions of the
reference, which the variant does not override.
"""

from __future__ import annotations

import textwrap

from variant import Variant, cell

_WINNER_TEMPLATE = """
def winner(board):
    lines = {lines}
    for i, j, k in lines:
        if board[i] != 0 and board[i] == board[j] == board[k]:
            return int(board[i])
    return 0
"""
_ROWS_COLS = "[(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8)"

VARIANTS = (
    # ---------------------------------------------------------------- winner
    Variant("winner_numpy_sums", "winner", True, cell("""
        import numpy as np


        def winner(board):
            grid = np.asarray(board).reshape(3, 3)
            sums = [*grid.sum(axis=0), *grid.sum(axis=1), np.trace(grid),
                    np.trace(np.fliplr(grid))]
            if 3 in sums:
                return 1
            if -3 in sums:
                return -1
            return 0
        """)),
    Variant("winner_string_board", "winner", True, cell("""
        def winner(board):
            text = "".join({1: "X", -1: "O", 0: "."}[int(v)] for v in board)
            for line in ("012", "345", "678", "036", "147", "258", "048", "246"):
                marks = {text[int(c)] for c in line}
                if marks == {"X"}:
                    return 1
                if marks == {"O"}:
                    return -1
            return 0
        """)),
    Variant("winner_no_diagonals", "winner", False,
            cell(_WINNER_TEMPLATE.format(lines=_ROWS_COLS + "]")),
            mistake="misses both diagonals"),
    Variant("winner_no_anti_diagonal", "winner", False,
            cell(_WINNER_TEMPLATE.format(lines=_ROWS_COLS + ", (0, 4, 8)]")),
            mistake="misses the anti-diagonal 2-4-6"),
    # ---------------------------------------------------------------- legal_moves
    Variant("legal_moves_tuple_numpy", "legal_moves", True, cell("""
        import numpy as np


        def legal_moves(board):
            b = np.asarray(board)
            if winner(b) != 0:
                return ()
            return tuple(int(c) for c in np.flatnonzero(b == 0))
        """)),
    Variant("legal_moves_after_a_win", "legal_moves", False, cell("""
        def legal_moves(board):
            return [c for c in range(9) if board[c] == 0]
        """), mistake="still lists the empty cells of a won board"),
    Variant("legal_moves_unsorted", "legal_moves", False, cell("""
        def legal_moves(board):
            if winner(board) != 0:
                return []
            return [c for c in range(8, -1, -1) if board[c] == 0]
        """), mistake="lists the empty cells in decreasing order"),
    Variant("legal_moves_occupied_cells", "legal_moves", False, cell("""
        def legal_moves(board):
            if winner(board) != 0 or all(board):
                return []
            return list(range(9))
        """), mistake="includes occupied cells"),
    # ---------------------------------------------------------------- reachable_boards
    Variant("reachable_boards_recursive_list", "reachable_boards", True, cell("""
        def reachable_boards():
            seen = {}

            def visit(board, player):
                if board in seen:
                    return
                seen[board] = True
                for cell in legal_moves(board):
                    visit(board[:cell] + (player,) + board[cell + 1:], -player)

            visit((0,) * 9, 1)
            return list(seen)
        """)),
    Variant("reachable_boards_continues_after_win", "reachable_boards", False, cell("""
        def reachable_boards():
            seen, frontier = {(0,) * 9}, [(0,) * 9]
            while frontier:
                board = frontier.pop()
                player = 1 if sum(board) == 0 else -1
                for cell in [c for c in range(9) if board[c] == 0]:
                    nxt = board[:cell] + (player,) + board[cell + 1:]
                    if nxt not in seen:
                        seen.add(nxt)
                        frontier.append(nxt)
            return seen
        """), mistake="keeps playing after a win"),
    Variant("reachable_boards_no_terminal", "reachable_boards", False, cell("""
        def reachable_boards():
            seen, frontier = {(0,) * 9}, [(0,) * 9]
            while frontier:
                board = frontier.pop()
                player = 1 if sum(board) == 0 else -1
                for cell in legal_moves(board):
                    nxt = board[:cell] + (player,) + board[cell + 1:]
                    if nxt not in seen and legal_moves(nxt):
                        seen.add(nxt)
                        frontier.append(nxt)
            return seen
        """), mistake="leaves out the terminal boards"),
    Variant("reachable_boards_o_first", "reachable_boards", False, cell("""
        def reachable_boards():
            seen, frontier = {(0,) * 9}, [(0,) * 9]
            while frontier:
                board = frontier.pop()
                player = -1 if sum(board) == 0 else 1
                for cell in legal_moves(board):
                    nxt = board[:cell] + (player,) + board[cell + 1:]
                    if nxt not in seen:
                        seen.add(nxt)
                        frontier.append(nxt)
            return seen
        """), mistake="O moves first"),
    # ---------------------------------------------------------------- value_iteration_vs_random
    Variant("value_iteration_vs_random_expectimax_strings", "value_iteration_vs_random", True,
            cell("""
        from functools import lru_cache


        def value_iteration_vs_random(gamma=1.0, eps=1e-12):
            # One recursive evaluation of the Bellman equation; boards as strings inside.
            lines = ("012", "345", "678", "036", "147", "258", "048", "246")

            def won(text, mark):
                return any(all(text[int(c)] == mark for c in line) for line in lines)

            @lru_cache(maxsize=None)
            def value(text):
                best = -2.0
                for a in [i for i in range(9) if text[i] == "."]:
                    after = text[:a] + "X" + text[a + 1:]
                    if won(after, "X"):
                        q = 1.0
                    elif "." not in after:
                        q = 0.0
                    else:
                        replies = [i for i in range(9) if after[i] == "."]
                        q = 0.0
                        for o in replies:
                            nxt = after[:o] + "O" + after[o + 1:]
                            q += -1.0 if won(nxt, "O") else (
                                gamma * value(nxt) if "." in nxt else 0.0)
                        q /= len(replies)
                    best = max(best, q)
                return best

            code = {1: "X", -1: "O", 0: "."}
            V = {}
            for board in reachable_boards():
                if legal_moves(board) and sum(board) == 0:
                    V[board] = value("".join(code[v] for v in board))
            return V
        """)),
    Variant("value_iteration_vs_random_gauss_seidel_all_keys", "value_iteration_vs_random", True,
            cell("""
        def value_iteration_vs_random(gamma=1.0, eps=1e-12):
            # In-place sweeps over every reachable board (O-to-move and terminal keys too).
            boards = sorted(reachable_boards(), key=lambda b: -sum(map(abs, b)))
            V = {b: 0.0 for b in boards}
            mine = [b for b in boards if legal_moves(b) and sum(b) == 0]
            while True:
                delta = 0.0
                for s in mine:
                    best = -2.0
                    for a in legal_moves(s):
                        after = play(s, a, 1)
                        if winner(after) == 1:
                            q = 1.0
                        elif not legal_moves(after):
                            q = 0.0
                        else:
                            replies = legal_moves(after)
                            q = sum((-1.0 if winner(play(after, o, -1)) == -1 else
                                     gamma * V[play(after, o, -1)]) for o in replies)
                            q /= len(replies)
                        best = max(best, q)
                    delta = max(delta, abs(best - V[s]))
                    V[s] = best
                if delta <= eps:
                    return V
        """)),
    Variant("value_iteration_vs_random_minimax_opponent", "value_iteration_vs_random", False,
            cell("""
        def value_iteration_vs_random(gamma=1.0, eps=1e-12):
            states = [b for b in reachable_boards() if legal_moves(b) and sum(b) == 0]
            V = {s: 0.0 for s in states}
            while True:
                new = {}
                for s in states:
                    best = -2.0
                    for a in legal_moves(s):
                        after = play(s, a, 1)
                        if winner(after) == 1:
                            q = 1.0
                        elif not legal_moves(after):
                            q = 0.0
                        else:
                            q = min(-1.0 if winner(play(after, o, -1)) == -1 else
                                    (gamma * V[play(after, o, -1)]
                                     if legal_moves(play(after, o, -1)) else 0.0)
                                    for o in legal_moves(after))
                        best = max(best, q)
                    new[s] = best
                delta = max(abs(new[s] - V[s]) for s in states)
                V = new
                if delta <= eps:
                    return V
        """), mistake="a perfect (minimax) O instead of the random one"),
)


def _vi_variant(name: str, mistake: str, weight: str, o_win: str, backup: str) -> Variant:
    source = cell(f"""
        def value_iteration_vs_random(gamma=1.0, eps=1e-12):
            states = [b for b in reachable_boards() if legal_moves(b) and sum(b) == 0]
            V = {{s: 0.0 for s in states}}
            while True:
                new = {{}}
                for s in states:
                    best = -2.0
                    for a in legal_moves(s):
                        after = play(s, a, 1)
                        if winner(after) == 1:
                            q = 1.0
                        elif not legal_moves(after):
                            q = 0.0
                        else:
                            replies = legal_moves(after)
                            q = 0.0
                            for o in replies:
                                nxt = play(after, o, -1)
                                r = {o_win} if winner(nxt) == -1 else 0.0
                                v = V[nxt] if legal_moves(nxt) else 0.0
                                q += ({backup}) * {weight}
                        best = max(best, q)
                    new[s] = best
                delta = max(abs(new[s] - V[s]) for s in states)
                V = new
                if delta <= eps:
                    return V
        """)
    return Variant(name, "value_iteration_vs_random", False, source, mistake=mistake)


def _greedy_variant(name: str, correct: bool, body: str, mistake: str = "") -> Variant:
    source = cell("""
        import numpy as np


        def greedy_move(V, board, gamma=1.0):
            def q_of(a):
                after = play(board, a, 1)
                if winner(after) == 1:
                    return 1.0
                if not legal_moves(after):
                    return 0.0
                replies = legal_moves(after)
                total = 0.0
                for o in replies:
                    nxt = play(after, o, -1)
                    if winner(nxt) == -1:
                        total -= 1.0
                    elif legal_moves(nxt):
                        total += gamma * V[nxt]
                return total / len(replies)

        """) + textwrap.indent(textwrap.dedent(body).strip() + "\n", "    ")
    return Variant(name, "greedy_move", correct, source, mistake=mistake)


VARIANTS += (
    _vi_variant("value_iteration_vs_random_weights_over_nine_cells", "O's reply weighted 1/9",
                "(1 / 9)", "-1.0", "r + gamma * v"),
    _vi_variant("value_iteration_vs_random_o_win_positive", "O's win rewarded +1",
                "(1 / len(replies))", "1.0", "r + gamma * v"),
    _vi_variant("value_iteration_vs_random_gamma_on_reward", "γ (r + V) instead of r + γ V",
                "(1 / len(replies))", "-1.0", "gamma * (r + v)"),
    _vi_variant("value_iteration_vs_random_ignores_gamma", "γ is ignored",
                "(1 / len(replies))", "-1.0", "r + v"),
    _greedy_variant("greedy_move_last_maximiser", True, """
        moves = legal_moves(board)
        values = [q_of(a) for a in moves]
        best = max(values)
        return [a for a, v in zip(moves, values) if v >= best - 1e-12][-1]
        """),
    _greedy_variant("greedy_move_numpy_argmax_reversed", True, """
        moves = legal_moves(board)[::-1]
        return np.int64(moves[int(np.argmax([q_of(a) for a in moves]))])
        """),
    _greedy_variant("greedy_move_immediate_reward", False, """
        moves = legal_moves(board)
        won = [1.0 if winner(play(board, a, 1)) == 1 else 0.0 for a in moves]
        return moves[int(np.argmax(won))]
        """, mistake="maximises the immediate reward only"),
    _greedy_variant("greedy_move_ignores_gamma", False, """
        moves = legal_moves(board)
        gamma = 1.0  # noqa: F841 - the mistake: the argument is overwritten, not used
        return moves[int(np.argmax([q_of(a) for a in moves]))]
        """, mistake="ignores γ"),
    Variant("minimax_value_negamax_numpy", "minimax_value", True, cell("""
        import numpy as np


        def minimax_value(board):
            memo = {}

            def negamax(b, player):
                # The value for `player`, who is to move on b (an int8 array).
                key = (b.tobytes(), player)
                if key not in memo:
                    w = winner(tuple(int(v) for v in b))
                    if w != 0 or (b != 0).all():
                        memo[key] = w * player
                    else:
                        best = -2
                        for a in np.flatnonzero(b == 0):
                            b[a] = player
                            best = max(best, -negamax(b, -player))
                            b[a] = 0
                        memo[key] = best
                return memo[key]

            b = np.array(board, dtype=np.int8)
            player = 1 if b.sum() == 0 else -1
            return int(negamax(b, player) * player)
        """)),
    Variant("minimax_value_max_everywhere", "minimax_value", False, cell("""
        from functools import lru_cache


        @lru_cache(maxsize=None)
        def minimax_value(board):
            board = tuple(board)
            if not legal_moves(board):
                return winner(board)
            player = 1 if sum(board) == 0 else -1
            return max(minimax_value(play(board, a, player)) for a in legal_moves(board))
        """), mistake="max everywhere: O maximises too"),
    Variant("minimax_value_wrong_player", "minimax_value", False, cell("""
        from functools import lru_cache


        @lru_cache(maxsize=None)
        def minimax_value(board):
            board = tuple(board)
            if not legal_moves(board):
                return winner(board)
            player = -1 if sum(board) == 0 else 1
            values = [minimax_value(play(board, a, player)) for a in legal_moves(board)]
            return max(values) if player == 1 else min(values)
        """), mistake="the wrong player to move"),
)
