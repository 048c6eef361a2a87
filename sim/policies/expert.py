"""An expert that knows the map and acts well from any state.

A cost-to-go field is computed once per arena on a grid over the inflated
static map (Dijkstra on the 8-connected grid, scipy.sparse.csgraph; cells
near obstacles cost more, so the expert keeps a margin).  From any pose the
expert considers a few wheel commands — pure pursuit of the point a
look-ahead distance down the field, and a fan of fixed turns — rolls each out
as an exact arc for ``horizon_s``, and takes the one ending lowest on the
field whose arc stays in free space.  The rollout is what lets it act well
from states where the robot (which can neither stop nor turn on the spot)
faces an obstacle.  It labels states for the paper's CRMSE fitness and is a
reference row in reports.  It does not know where moving obstacles are.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..arena import Arena, ArenaError
from ..geometry import static_clearances
from ..grid_planner import clearance_grid
from ..kinematic import KinematicWorld
from ..robot import KHEPERA3, Robot

#: grid points x obstacles up to which the clearances are one NumPy array; a map's thousands of boxes would
#: make it gigabytes (a 1901-box floor at 2 cm: 15 GB)
DENSE_CLEARANCES = 20_000_000
MAX_POINTS = 1_500_000  # points of the grid at most: a larger arena gets larger cells


class ExpertPolicy:
    """Policy ``obs -> (v_r, v_l)`` for robots in ``env``; needs ``x_cm``, ``y_cm``,
    ``heading_rad`` in the observation (the simulator provides them).

    Parameters
    ----------
    env : Arena
    cell_cm : float, grid spacing of the cost-to-go field; halved, and halved again, when it finds no way
        (a grid too coarse misses a passage little wider than the robot).
    margin_cm : float, clearance beyond the robot's radius below which cells cost more.
    lookahead_cm : float, how far along the field's descent the steering point lies.
    gain_per_rad : float, turn gain (the turn saturates at 1 / gain rad of heading error).
    horizon_s : float, how far ahead each candidate command is rolled out.
    """

    TURNS = (-1.0, -0.6, -0.3, 0.0, 0.3, 0.6, 1.0)

    def __init__(
        self,
        env: Arena,
        *,
        cell_cm: float = 2.0,
        margin_cm: float = 8.0,
        lookahead_cm: float = 12.0,
        gain_per_rad: float = 3.0,
        horizon_s: float = 1.5,
        robot: Robot = KHEPERA3,
    ):
        self.env, self.robot = env, robot
        self.horizon_s = float(horizon_s)
        self.lookahead, self.gain = float(lookahead_cm), float(gain_per_rad)
        cell_cm = max(float(cell_cm), math.sqrt(env.width * env.height / MAX_POINTS))
        for cell in (cell_cm, cell_cm / 2.0, cell_cm / 4.0):  # a coarse grid can miss a narrow passage
            self._plan(cell, margin_cm)
            if np.isfinite(self.cost[tuple(self._cell(*env.start[:2]))]):
                break
        else:
            raise ArenaError(f"{env.source}: the expert finds no path from the start")

    def _plan(self, cell_cm: float, margin_cm: float):
        """The grid of ``cell_cm`` over the arena: its free and safe points and the cost-to-go of each."""
        env, robot = self.env, self.robot
        self.cell = cell_cm
        nx_, ny_ = int(math.ceil(env.width / cell_cm)) + 1, int(math.ceil(env.height / cell_cm)) + 1
        xs, ys = np.arange(nx_) * cell_cm, np.arange(ny_) * cell_cm
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        if gx.size * (len(env.circles) + len(env.boxes)) <= DENSE_CLEARANCES:
            d = static_clearances(env, gx, gy)
            clear = d["walls"]
            for key in ("circles", "boxes"):
                if d[key].size:
                    clear = np.minimum(clear, d[key].min(-1))
        else:  # a map's thousands of boxes: no array per box, the box hierarchy instead
            clear = clearance_grid(KinematicWorld([replace(env, moving=())]).packed, xs * 1.0, ys * 1.0)
        free = clear >= robot.radius_cm + 0.5
        # the rollouts' test, stricter by half a cell diagonal (points are read at the nearest cell)
        self.safe = clear >= robot.radius_cm + 0.5 + cell_cm * math.sqrt(0.5)
        # cost per cm: 1 in the open, rising to 1 + 4 at the robot's radius
        weight = 1.0 + 4.0 * np.clip(1.0 - (clear - robot.radius_cm) / margin_cm, 0.0, 1.0)
        self.free, self.xs, self.ys = free, xs, ys
        self.cost = self._cost_to_go(free, weight, gx, gy)

    def _cell(self, x, y):
        i = np.clip(np.rint(np.asarray(x) / self.cell).astype(int), 0, len(self.xs) - 1)
        j = np.clip(np.rint(np.asarray(y) / self.cell).astype(int), 0, len(self.ys) - 1)
        return np.stack([i, j])

    def _cost_to_go(self, free, weight, gx, gy):
        nx_, ny_ = free.shape
        idx = np.arange(nx_ * ny_).reshape(nx_, ny_)
        rows, cols, vals = [], [], []
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a = idx[max(0, -di) : nx_ - max(0, di), max(0, -dj) : ny_ - max(0, dj)]
            b = idx[max(0, di) : nx_ - max(0, -di) or None, max(0, dj) : ny_ - max(0, -dj) or None]
            a, b = a.ravel(), b.ravel()
            ok = free.ravel()[a] & free.ravel()[b]
            length = self.cell * math.hypot(di, dj)
            cost = length * 0.5 * (weight.ravel()[a] + weight.ravel()[b])
            rows += [a[ok], b[ok]]
            cols += [b[ok], a[ok]]
            vals += [cost[ok], cost[ok]]
        from scipy.sparse import coo_matrix  # here, not at import: scipy.sparse costs 0.7 s to load
        from scipy.sparse.csgraph import dijkstra

        graph = coo_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nx_ * ny_,) * 2
        ).tocsr()
        gxg, gyg, gr = self.env.goal
        in_goal = free & (np.hypot(gx - gxg, gy - gyg) <= gr)
        if not in_goal.any():  # a goal closer to a wall than the radius: its nearest free cells
            dist = np.where(free, np.hypot(gx - gxg, gy - gyg), np.inf)
            in_goal = free & (dist <= dist.min() + self.cell)
            if not np.isfinite(dist.min()) or dist.min() > gr + self.cell:
                raise ArenaError(f"{self.env.source}: the expert finds no free cell at the goal")
        cost = dijkstra(graph, directed=False, indices=idx[in_goal], min_only=True)
        return cost.reshape(nx_, ny_)

    def cost_at(self, x, y) -> np.ndarray:
        """Cost-to-go (weighted cm) at points, from the nearest grid cell."""
        i, j = self._cell(x, y)
        return self.cost[i, j]

    def _target(self, x: float, y: float) -> tuple[float, float]:
        """Walk down the field (steepest 8-neighbour descent) for the look-ahead distance."""
        i, j = (int(v) for v in self._cell(x, y))
        walked = 0.0
        while walked < self.lookahead:
            best, step = self.cost[i, j], None
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    a, b = i + di, j + dj
                    if (
                        (di or dj)
                        and 0 <= a < self.cost.shape[0]
                        and 0 <= b < self.cost.shape[1]
                        and self.cost[a, b] < best
                    ):
                        best, step = self.cost[a, b], (a, b)
            if step is None:
                break
            walked += self.cell * math.hypot(step[0] - i, step[1] - j)
            i, j = step
        return self.xs[i], self.ys[j]

    def _speeds(self, turn: float) -> tuple[float, float]:
        v_min, v_max = self.robot.v_min_cm_s, self.robot.v_max_cm_s
        return v_max - max(0.0, -turn) * (v_max - v_min), v_max - max(0.0, turn) * (v_max - v_min)

    def _arc_score(self, x, y, heading, v_r, v_l) -> tuple[int, float]:
        """(-points of the exact arc that stay safe before the first that does not,
        cost-to-go at the last safe one): smaller is better."""
        v = 0.5 * (v_r + v_l)
        w = (v_r - v_l) / self.robot.axle_length_cm
        t = np.linspace(0.0, self.horizon_s, 16)[1:]
        if abs(w) < 1e-12:
            px, py = x + v * t * math.cos(heading), y + v * t * math.sin(heading)
        else:
            px = x + v / w * (np.sin(heading + w * t) - math.sin(heading))
            py = y - v / w * (np.cos(heading + w * t) - math.cos(heading))
        i, j = self._cell(px, py)
        ok = self.safe[i, j]
        n_safe = int(np.argmin(ok)) if not ok.all() else ok.size
        goal = np.hypot(px - self.env.goal[0], py - self.env.goal[1]) <= self.env.goal[2]
        if goal[:n_safe].any():
            return (-ok.size, -1.0)  # reaches the goal safely
        cost = float(self.cost[i[n_safe - 1], j[n_safe - 1]]) if n_safe else math.inf
        return (-n_safe, cost)

    def __call__(self, obs):
        x = np.asarray(obs["x_cm"], dtype=np.float64).reshape(-1)
        y = np.asarray(obs["y_cm"], dtype=np.float64).reshape(-1)
        heading = np.asarray(obs["heading_rad"], dtype=np.float64).reshape(-1)
        v_r, v_l = np.empty_like(x), np.empty_like(x)
        for b in range(x.size):
            tx, ty = self._target(x[b], y[b])
            if (tx, ty) == (x[b], y[b]):
                tx, ty = self.env.goal[:2]
            err = (math.atan2(ty - y[b], tx - x[b]) - heading[b] + math.pi) % (2 * math.pi) - math.pi
            pursuit = min(max(self.gain * err, -1.0), 1.0)
            best_turn, best_score = pursuit, self._arc_score(x[b], y[b], heading[b], *self._speeds(pursuit))
            if best_score[0] > -15:  # pursuit runs into something: take the turn that stays safe longest
                for turn in self.TURNS:
                    score = self._arc_score(x[b], y[b], heading[b], *self._speeds(turn))
                    if score < best_score:
                        best_turn, best_score = turn, score
            v_r[b], v_l[b] = self._speeds(best_turn)
        return v_r, v_l
