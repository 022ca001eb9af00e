"""Initial particle distributions (DESIGN §2.2): reproducible, on the surface, off obstacles."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.medium import distributions
from wipecli.medium.distributions import ParticleFileError, cluster_centres, clusters, uniform

SIZE = (0.40, 0.28)


def glass(points: np.ndarray) -> np.ndarray:
    """An obstacle footprint: a disc of radius 5 cm at (0.2, 0.14)."""
    return np.hypot(points[:, 0] - 0.2, points[:, 1] - 0.14) <= 0.05


def make(kind: str, seed: int, blocked=None) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        return uniform(400, SIZE, blocked, rng)
    return clusters(400, SIZE, 3, 0.03, 0.2, blocked, rng)


@pytest.mark.parametrize("kind", ["uniform", "clusters"])
def test_same_seed_gives_identical_positions_and_another_seed_does_not(kind):
    first, again, other = make(kind, 0, glass), make(kind, 0, glass), make(kind, 1, glass)
    assert first.shape == (400, 2)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


@pytest.mark.parametrize("kind", ["uniform", "clusters"])
@pytest.mark.parametrize("seed", range(5))
def test_no_particle_outside_the_surface_or_under_an_obstacle(kind, seed):
    xy = make(kind, seed, glass)
    assert np.all((xy >= 0.0) & (xy <= SIZE))
    assert not glass(xy).any()


@pytest.mark.parametrize("seed", range(5))
def test_cluster_centres_keep_two_sigma_from_the_edges_and_off_obstacles(seed):
    sigma = 0.05
    centres = cluster_centres(SIZE, 4, sigma, glass, np.random.default_rng(seed))
    assert centres.shape == (4, 2)
    assert np.all(centres >= 2 * sigma)
    assert np.all(centres <= np.array(SIZE) - 2 * sigma)
    assert not glass(centres).any()


def test_clustered_particles_gather_around_the_drawn_centres():
    """With no uniform share, every particle lies near one of the centres clusters() used."""
    sigma = 0.01
    centres = cluster_centres(SIZE, 3, sigma, None, np.random.default_rng(7))
    xy = clusters(400, SIZE, 3, sigma, 0.0, None, np.random.default_rng(7))
    distance = np.hypot(*(xy[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)).min(axis=1)
    assert distance.max() < 6 * sigma
    nearest = np.hypot(*(xy[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)).argmin(axis=1)
    assert len(set(nearest.tolist())) == 3


def test_uniform_fraction_spreads_particles_over_the_surface():
    sigma = 0.01
    centres = cluster_centres(SIZE, 1, sigma, None, np.random.default_rng(3))
    xy = clusters(400, SIZE, 1, sigma, 0.5, None, np.random.default_rng(3))
    far = np.hypot(*(xy - centres[0]).T) > 6 * sigma
    assert 150 <= far.sum() <= 210  # about half, minus the uniform ones that land near the centre


def test_everything_blocked_raises_instead_of_looping_forever():
    with pytest.raises(ValueError, match="blocked"):
        uniform(10, SIZE, lambda p: np.ones(len(p), bool), np.random.default_rng(0))
    with pytest.raises(ValueError, match="cluster centres"):
        clusters(10, SIZE, 2, 0.02, 0.0, lambda p: np.ones(len(p), bool), np.random.default_rng(0))


def test_invalid_arguments_are_rejected():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="no room for cluster centres"):
        clusters(10, SIZE, 2, 0.08, 0.0, None, rng)
    with pytest.raises(ValueError, match="uniform_fraction"):
        clusters(10, SIZE, 2, 0.02, 1.5, None, rng)
    with pytest.raises(ValueError, match="clusters must be >= 1"):
        clusters(10, SIZE, 0, 0.02, 0.5, None, rng)
    with pytest.raises(ValueError, match="surface size"):
        uniform(10, (0.4, -1.0), None, rng)
    with pytest.raises(ValueError, match="must return shape"):
        uniform(10, SIZE, lambda p: np.zeros(3, bool), rng)


def test_from_file_reads_x_and_y_ignoring_other_columns(tmp_path):
    path = tmp_path / "crumbs.csv"
    path.write_text("id,y,x,note\n0,0.10,0.20,a\n\n1,0.05,0.30,b\n")
    np.testing.assert_array_equal(
        distributions.from_file(path, size=SIZE), [[0.2, 0.1], [0.3, 0.05]]
    )


def test_from_file_with_only_a_header_is_rejected(tmp_path):
    """A medium has at least one particle, as a generated one (count >= 1) does."""
    path = tmp_path / "none.csv"
    path.write_text("x,y\n\n")
    with pytest.raises(ParticleFileError, match="header but no particles") as info:
        distributions.from_file(path)
    assert info.value.line == 1


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("x,y\n0.1,0.1\n0.2,abc\n", 3, "y must be a number"),
        ("x,y\n0.1,nan\n", 2, "must be finite"),
        ("x,y\n0.1\n", 2, "expected 2 columns"),
        ("x,y\n0.1,0.1\n0.1,0.1,0.2\n", 3, "expected 2 columns, got 3"),
        ("a,b\n0.1,0.1\n", 1, "must name columns 'x' and 'y'"),
        ("", 1, "empty file"),
        ("x,y\n0.1,0.1\n0.5,0.1\n", 3, "outside the surface"),
    ],
)
def test_from_file_errors_name_the_file_and_line(tmp_path, text, line, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ParticleFileError, match=message) as caught:
        distributions.from_file(path, size=SIZE)
    assert caught.value.line == line
    assert isinstance(caught.value, ValueError)
    assert f"bad.csv, line {line}:" in str(caught.value)


def test_from_file_reads_past_a_byte_order_mark(tmp_path):
    path = tmp_path / "exported.csv"
    path.write_bytes(b"\xef\xbb\xbfx,y\n0.2,0.1\n")
    np.testing.assert_array_equal(distributions.from_file(path, size=SIZE), [[0.2, 0.1]])


def test_from_file_holds_at_most_max_count_particles(tmp_path):
    path = tmp_path / "many.csv"
    path.write_text("x,y\n" + "0.1,0.1\n\n" * 3)
    assert len(distributions.from_file(path, max_count=3)) == 3
    with pytest.raises(ParticleFileError, match="more than 2 particles") as info:
        distributions.from_file(path, max_count=2)
    assert info.value.line == 6  # the third particle's row; blank rows do not count


def test_from_file_missing_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read particle file"):
        distributions.from_file(tmp_path / "missing.csv")
