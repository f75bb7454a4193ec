import json

import pytest
from _composer_support import Constant, Seek, make_skill

from composer import RunRecorder, TransferConfig, evaluate
from composer.transfer import HEADERS, TransferRow
from primitives.tables import parse_markdown_table


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    skills = [make_skill(Seek(), version="seek"), make_skill(Constant(0.0), version="still")]
    config = TransferConfig(worlds=("boundary-free", "continuous-path"), episodes=2, episode_steps=220)
    path = tmp_path_factory.mktemp("transfer") / "transfer.rrd"
    with RunRecorder(path, scenes=2) as recorder:
        return evaluate(skills, config, recorder), path


def test_evaluate_prints_table_5_with_all_columns(report):
    report, _ = report
    text = report.text().splitlines()
    assert all(h in text[0] for h in HEADERS)
    assert len(report.rows) == 4 and len(text) == 2 + 4
    seek, still = report.rows[0], report.rows[1]
    assert (seek.world, seek.primitive, seek.agent, seek.episode_steps, seek.episodes) == (
        "boundary-free", "forward-to-goal@seek", "standin", 220, 2)
    assert seek.arrive_rate == 1.0 and seek.collision_rate == 0.0 and 100 < seek.mean_steps_to_arrive < 220
    assert seek.median_final_distance < 0.5 and seek.pass_through_rate == 0.0
    assert still.arrive_rate == 0.0 and still.mean_steps_to_arrive is None and "-" in still.cells()[-1]
    assert seek.average_reward > still.average_reward and seek.reward_std >= 0.0


def test_the_json_and_markdown_hold_the_same_table(report, tmp_path):
    report, _ = report
    json_path, md_path = report.write(tmp_path)
    data = json.loads(json_path.read_text())
    headers, rows = parse_markdown_table(md_path.read_text())
    assert headers == data["columns"] == list(HEADERS)
    assert rows == [TransferRow(**row).cells() for row in data["rows"]]
    for row, cells in zip(data["rows"], rows, strict=True):
        assert float(cells[5]) == pytest.approx(row["average_reward"], abs=0.005)
        assert float(cells[6]) == pytest.approx(row["reward_std"], abs=0.005)
        assert float(cells[7].rstrip("%")) == pytest.approx(100 * row["arrive_rate"], abs=0.05)
    assert len(data["episodes"]) == 2 * 2 * 2 and data["config"]["episode_steps"] == 220


def test_the_transfer_recording_puts_each_world_in_its_own_scene(report):
    from test_recording import read_back

    _, path = report
    times, static, _, _ = read_back(path)
    assert "/world/continuous-path/walls" in static
    assert "/world/boundary-free/walls" not in static  # that world has none
    # each world's car shows from that world's first episode on, not before
    first = {w: min(times[f"/world/{w}/car/chassis"]) for w in ("boundary-free", "continuous-path")}
    assert first["boundary-free"] == 0 < first["continuous-path"]
    assert min(times["/world/continuous-path/car"]) == first["continuous-path"] + 1
