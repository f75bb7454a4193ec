import numpy as np

from primitives.runs.metrics import MetricsLog, MetricsTail, read_metrics


def test_the_tail_reads_each_row_once_and_all_of_them_match_read_metrics(tmp_path):
    log, tail = MetricsLog(tmp_path), MetricsTail(tmp_path)
    assert all(len(columns["step"]) == 0 for columns in tail.read().values())  # no files yet
    for step in range(1, 4):
        log.log("steps", step, 0, 0.5 * step, None, None)
    log.flush()
    first = tail.read()["steps"]
    np.testing.assert_array_equal(first["step"], [1, 2, 3])
    assert np.isnan(first["critic_loss"]).all()
    log.log("steps", 4, 0, 2.0, 0.1, 0.2)
    log.log("evaluations", 4, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 400, 1)
    log.flush()
    second = tail.read()
    np.testing.assert_array_equal(second["steps"]["step"], [4])
    assert second["steps"]["actor_loss"][0] == 0.2 and second["evaluations"]["step"].tolist() == [4]
    assert len(tail.read()["steps"]["step"]) == 0  # nothing new
    np.testing.assert_array_equal(read_metrics(tmp_path)["steps"]["reward"], [0.5, 1.0, 1.5, 2.0])
