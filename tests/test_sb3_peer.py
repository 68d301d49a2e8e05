"""A few of SB3's and sb3-contrib's own tests, run against our classes (the CI subset of the peer tests).

``benchmarks/sb3_peer_tests.py`` fetches the installed versions' sdists with pip (PyPI must be reachable: a failed
download fails this test, it is not skipped), inserts ``from sb3_pgx import <Ours> as <Peer>`` into their test files
and compares each test with an unmodified control run. Here every class runs one test (one control process per peer
class plus one process per class); the whole script (``python benchmarks/sb3_peer_tests.py``) runs all of them. Set
``SB3_PEER_SDIST_DIR`` to keep the downloaded sdists between runs.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "sb3_peer_tests.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("sb3_peer_tests", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


peer = _load_script()

#: per peer: node ids of one test file, written with the peer's name
SUBSET = {
    # test_cnn[True-PPO]: SB3's share_features_extractor=True, which PPG once refused
    "PPO": ["test_run.py::test_advantage_normalization[True-PPO]", "test_cnn.py::test_cnn[True-PPO]"],
    # test_save_load[A2C]: get/set_parameters of every saved state, which ACKTR's K-FAC state once broke
    "A2C": ["test_run.py::test_advantage_normalization[True-A2C]", "test_save_load.py::test_save_load[A2C]"],
    "TRPO": ["test_run.py::test_trpo[CartPole-v1]"],
}


@pytest.fixture(scope="module")
def sdist_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    kept = os.environ.get("SB3_PEER_SDIST_DIR")
    return Path(kept) if kept else tmp_path_factory.mktemp("sdists")


@pytest.mark.parametrize("peer_name", sorted(SUBSET))
def test_sb3_tests_pass_with_our_classes(peer_name: str, sdist_dir: Path) -> None:
    classes = [name for name, (peer_class, _) in peer.PEERS.items() if peer_class == peer_name]
    selection = peer.parse_tests([",".join(SUBSET[peer_name])])
    lines: list[str] = []
    results = peer.run(classes, selection, sdist_dir, timeout=300, log=lines.append)
    assert [r.name for r in results] == classes
    for result in results:
        assert result.run == len(SUBSET[peer_name]), (result.name, lines, result.unmatched)
        assert not result.regressions, (result.name, result.regressions)
        assert not result.failed_both, (result.name, result.failed_both)  # the control run must pass


def test_known_by_design_applies_only_to_its_cause() -> None:
    test_id = "test_run.py::test_ppo_warnings"
    known = peer.known_for("AdaptiveKLPPO")
    assert test_id in known
    control = {test_id: peer.Outcome("passed")}
    by_design = peer.Outcome("failed", "Failed: DID NOT WARN", "Emitted: You are trying to run AdaptiveKLPPO on the GPU")
    other = peer.Outcome("failed", "assert 0.0 > 0", "loss = model.logger.name_to_value['train/loss']")
    for outcome, is_known in ((by_design, True), (other, False)):
        result = peer.ClassResult("AdaptiveKLPPO", "PPO")
        peer.compare(result, control, {test_id: outcome}, "AdaptiveKLPPO", known)
        assert (test_id in result.known, test_id in result.regressions) == (is_known, not is_known)


def test_alias_goes_after_the_imports() -> None:
    source = '"""doc"""\nimport os\nfrom x import (\n    PPO,\n)\n\nMODELS = [PPO]\nimport late\n'
    patched = peer.insert_alias(source, "KFoldPPO", "PPO")
    lines = patched.splitlines()
    assert lines[5].startswith("from sb3_pgx import KFoldPPO as PPO")
    assert lines.index("MODELS = [PPO]") > 5


def test_ids_map_between_runs() -> None:
    assert peer.to_ours("test_identity.py::test_discrete[env2-PPO]", "KFoldPPO", "PPO") == (
        "test_identity.py::test_discrete[env2-KFoldPPO]"
    )
    assert peer.to_peer("test_identity.py::test_discrete[env2-KFoldPPO]", "KFoldPPO", "PPO") == (
        "test_identity.py::test_discrete[env2-PPO]"
    )
    assert peer.to_peer("test_run.py::test_npg_x[NPG]", "NPG", "TRPO") == "test_run.py::test_npg_x[TRPO]"


@pytest.mark.parametrize(
    "argv",
    [["--classes", "PPO"], ["--classes", ""], ["--tests", ""], ["--out", "report.txt"], ["--timeout", "-1"], ["--bogus"]],
)
def test_bad_arguments_exit_2_with_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        sys.exit(peer.main(argv))
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "error" in err and "Traceback" not in err
