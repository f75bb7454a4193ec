"""Reading a Rerun recording back in tests: which entity was logged at which times, and the blueprint's views."""

from collections import defaultdict

from rerun.chunk import RrdReader


def entity_times(path, timeline: str = "step") -> tuple[dict[str, set[int]], set[str], set[str]]:
    """entity -> the ``timeline`` values it was logged at; the static entities; every timeline used."""
    times, static, timelines = defaultdict(set), set(), set()
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            static.add(chunk.entity_path)
            continue
        timelines |= set(chunk.timeline_names)
        if timeline in chunk.timeline_names:
            times[chunk.entity_path] |= set(chunk.to_record_batch().column(timeline).to_pylist())
    return times, static, timelines


def tracked_entities(path) -> list[str]:
    """The entities the blueprint's 3D views follow (``EyeControls3D.tracking_entity``)."""
    reader = RrdReader(path)
    tracked = []
    for blueprint in reader.blueprints():
        for chunk in reader.stream(store=blueprint):
            batch = chunk.to_record_batch()
            if "EyeControls3D:tracking_entity" in batch.schema.names:
                for value in batch.column("EyeControls3D:tracking_entity").to_pylist():
                    tracked += [v for v in (value or []) if v]
    return tracked


def entity_values(path, entity: str, component: str, timeline: str = "step") -> dict[int, list]:
    """``timeline`` value -> the ``component`` (e.g. ``"Points3D:positions"``) that ``entity`` had logged then."""
    values = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static or chunk.entity_path != entity or timeline not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        if component in batch.schema.names:
            values.update(zip(batch.column(timeline).to_pylist(), batch.column(component).to_pylist(), strict=True))
    return values
