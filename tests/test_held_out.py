"""Held-out arenas the oracle solves: redrawn where it cannot, the same where it can, cached once checked."""

from __future__ import annotations

import pytest

from sim import LEVELS, benchmark_arenas, generate_env, held_out
from sim.generate import _track_clear
from sim.held_out import REDRAW_STRIDE, check, oracle_failure, solved_suite


@pytest.mark.parametrize("level", list(LEVELS))
def test_the_first_held_out_arenas_of_every_level_are_solved_by_the_oracle(level):
    for arena in benchmark_arenas(level, 2):
        assert oracle_failure(arena) == ""


def test_a_draw_the_oracle_cannot_solve_is_drawn_again_from_the_next_seed_of_its_block(monkeypatch):
    seed = LEVELS["dense"].held_out_seed * 100_003
    real = held_out.oracle_failure
    monkeypatch.setattr(held_out, "oracle_failure", lambda a: "collided" if a.name == f"dense_{seed}" else real(a))
    got = check("dense", seed)
    assert got.draws == 2 and got.arena == generate_env(seed + REDRAW_STRIDE, level="dense")
    assert got.causes == (f"dense_{seed}: collided",)
    solved = check("dense", seed + 1)
    assert solved.draws == 1 and solved.arena == generate_env(seed + 1, level="dense")  # solved: never moved


def test_checked_arenas_are_read_from_the_cache_and_a_new_code_key_starts_afresh(tmp_path, monkeypatch):
    monkeypatch.setenv("FWDO_CACHE_DIR", str(tmp_path))
    first = solved_suite("sparse", 2, 7)
    assert [p.name for p in (tmp_path / "held-out").iterdir()] == [f"sparse_7_{held_out.code_key()}.pkl"]

    def no_check(arena):
        raise AssertionError("checked again")

    monkeypatch.setattr(held_out, "oracle_failure", no_check)
    assert solved_suite("sparse", 2, 7) == first
    monkeypatch.setattr(held_out, "code_key", lambda: "another")
    with pytest.raises(AssertionError, match="checked again"):
        solved_suite("sparse", 1, 7)


def test_an_unwritable_cache_only_costs_the_check_again(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("FWDO_CACHE_DIR", str(blocked))
    assert [c.draws for c in solved_suite("sparse", 1, 7)] == [1]


def test_crowds_movers_keep_clear_of_the_static_obstacles():
    for arena in benchmark_arenas("crowd", 5):
        assert arena.moving and all(_track_clear(arena, mover) for mover in arena.moving)
