from collections import defaultdict

from _composer_support import Seek, make_skill, two_leg_task
from _rrd import tracked_entities
from rerun.chunk import RrdReader

from composer import EPISODE_TIMELINE, STEP_TIMELINE, RunRecorder, TaskRunner

PER_TICK = [
    "/world/car", "/world/lidar/rays", "/world/lidar/hits",
    "/metrics/reward/total", "/metrics/reward/collision", "/metrics/reward/closeness",
    "/metrics/reward/linear_velocity", "/metrics/reward/angular_velocity",
    "/metrics/action/throttle", "/metrics/action/steering", "/metrics/policy/throttle", "/metrics/policy/steering",
    "/metrics/guard/time_to_collision", "/metrics/goal_distance",
]
PER_STEP = ["/world/goal", "/world/goal/radius", "/composer/active_primitive", "/composer/outcome"]
STATIC = ["/world/walls", "/world"]


def read_back(path):
    """entity -> set of `step` times, the static entities, and the timelines used, from an .rrd."""
    times, static, timelines = defaultdict(set), set(), set()
    reader = RrdReader(path)
    for chunk in reader.stream():
        if chunk.is_static:
            static.add(chunk.entity_path)
            continue
        timelines |= set(chunk.timeline_names)
        batch = chunk.to_record_batch()
        times[chunk.entity_path] |= set(batch.column(STEP_TIMELINE).to_pylist())
    return times, static, timelines, reader


def test_a_compose_runs_recording_holds_every_entity_for_every_step(tmp_path):
    path = tmp_path / "run.rrd"
    task = two_leg_task()
    with RunRecorder(path, name="test") as recorder, \
            TaskRunner(task, [make_skill(Seek()), make_skill(Seek())], observer=recorder) as runner:
        results = runner.run(2, seed=0)
    times, static, timelines, reader = read_back(path)
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    assert len(reader.store()) > 0  # the footer was written: the file was closed properly
    assert timelines == {STEP_TIMELINE, EPISODE_TIMELINE}  # no wall-clock log_time
    assert set(STATIC) <= static
    for part in ("chassis", "left_front_wheel", "right_rear_wheel", "left_steering_hinge", "laser"):  # URDF links
        assert times[f"/world/car/{part}"] >= set(range(1, max(times["/world/car"]) + 1)), part  # mesh, then poses
    assert tracked_entities(path) == ["world/car"]  # the 3D view follows the car
    start = 0
    for result in results:
        trail = f"/world/trajectory/episode_{result.episode}"
        handoff = start + result.steps[0].wait_steps + result.steps[0].steps
        assert handoff in times[f"/world/handoffs/episode_{result.episode}"]  # the second step took over there
        assert _strips_at(reader, trail, max(times[trail])) == len(result.steps)  # one strip per task step
        for step in result.steps:
            end = start + step.wait_steps + step.steps
            ticks = set(range(start + 1, end + 1))
            for entity in PER_TICK:
                assert ticks <= times[entity], (entity, step.name)
            for entity in PER_STEP[:3]:
                assert start in times[entity], (entity, step.name)
            assert end in times["/composer/outcome"] and end in times[trail], step.name
            start = end
        assert start in times["/metrics/episode/reward"]
    assert max(times["/world/car"]) == sum(r.total_steps for r in results)


def _strips_at(reader, entity, step):
    """How many line strips ``entity`` holds in its row at ``step``."""
    for chunk in reader.stream():
        if chunk.entity_path == entity and not chunk.is_static:
            batch = chunk.to_record_batch()
            for time, strips in zip(batch.column(STEP_TIMELINE).to_pylist(),
                                    batch.column("LineStrips3D:strips").to_pylist(), strict=True):
                if time == step:
                    return len(strips)
    return 0
