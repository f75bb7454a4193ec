"""A planar lidar: one ``rayTestBatch`` per scan from the racecar's ``hokuyo_joint`` link."""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np

from envs.layout import NUM_RAYS

FIELD_OF_VIEW_DEG = 270.0
"""The lidar's field of view, centred on the car's nose (thesis section 4.3)."""
MIN_RANGE = 0.25
"""m: nearer hits are not seen (the rays start this far out)."""
MAX_RANGE = 8.0
"""m: the rays' length; a ray that hits nothing reports this."""
CLEARANCE_RAY_START = 0.1
"""m: where ``Lidar.clearance_ahead``'s ray starts (from the lidar itself it can hit the resting car's chassis)."""
SENSOR = {"beams": NUM_RAYS, "field_of_view_deg": FIELD_OF_VIEW_DEG, "min_range_m": MIN_RANGE, "max_range_m": MAX_RANGE}
"""The lidar as a primitive's manifest describes it."""

_hit_fraction = itemgetter(2)


class Lidar:
    """``num_rays`` rays in a forward fan of ``fov`` radians, from ``min_range`` to ``max_range`` metres.

    Ray ``i`` points at angle ``-fov/2 + i * fov/(num_rays-1)`` from the car's nose (counter-clockwise
    positive, so ray 0 is on the right). A ray's hit fraction is where along the segment
    [min_range, max_range] it hit (1.0 for no hit). Optional range noise (Gaussian, std in metres)
    and dropout (probability that a ray reports no hit) come from the ``rng`` the env owns.
    """

    def __init__(
        self,
        client,
        body: int,
        link: int,
        *,
        num_rays: int = NUM_RAYS,
        fov: float = math.radians(FIELD_OF_VIEW_DEG),
        min_range: float = MIN_RANGE,
        max_range: float = MAX_RANGE,
        noise_std: float = 0.0,
        dropout: float = 0.0,
    ) -> None:
        if noise_std < 0.0:
            raise ValueError(f"lidar noise_std must be >= 0 metres, got {noise_std}")
        if not 0.0 <= dropout <= 1.0:
            raise ValueError(f"lidar dropout must be a probability in [0, 1], got {dropout}")
        self._body, self._link = body, link
        self._ray_test_batch = client.rayTestBatch  # bound once, see DiffDriveEnv
        self._link_state = client.getLinkState
        self._matrix = client.getMatrixFromQuaternion
        self.num_rays, self.fov = num_rays, fov
        self.min_range, self.max_range = min_range, max_range
        self.noise_std, self.dropout = noise_std, dropout
        angles = np.linspace(-fov / 2, fov / 2, num_rays)
        self.angles = angles
        directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(num_rays)], axis=1)
        self._starts = min_range * directions  # in the lidar link's frame
        self._spans = (max_range - min_range) * directions
        self._starts_list = self._starts.tolist()
        self._ends_list = (max_range * directions).tolist()

    def scan(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Cast the fan. Returns hit fractions ``(num_rays,)`` and world hit points ``(num_rays, 3)``.

        A ray that hits nothing reports fraction 1.0 and the point at ``max_range`` along the ray.
        """
        results = self._ray_test_batch(
            self._starts_list, self._ends_list, parentObjectUniqueId=self._body, parentLinkIndex=self._link
        )
        fraction = np.fromiter(map(_hit_fraction, results), dtype=np.float64, count=self.num_rays)
        if self.noise_std > 0.0 or self.dropout > 0.0:
            fraction = self.corrupt(fraction, rng)
        origin, orn = self._link_state(self._body, self._link)[:2]
        rotation = np.asarray(self._matrix(orn)).reshape(3, 3)
        return fraction, self.hit_points(fraction, origin, rotation)

    def clearance_ahead(self) -> float:
        """Metres from the lidar straight along the nose to the nearest hit (``max_range`` if none).

        Exact: no noise, no dropout and almost no blind zone (the ray starts ``CLEARANCE_RAY_START``
        out, clear of the car's own shapes, where the sensor's start ``min_range`` out). It is what the
        simulator knows, for an objective to score by; the observation's rays stay the sensor's.
        """
        hit = self._ray_test_batch(
            [[CLEARANCE_RAY_START, 0.0, 0.0]], [[self.max_range, 0.0, 0.0]], parentObjectUniqueId=self._body,
            parentLinkIndex=self._link,
        )[0]
        return CLEARANCE_RAY_START + (self.max_range - CLEARANCE_RAY_START) * float(hit[2])

    @property
    def local_rays(self) -> tuple[np.ndarray, np.ndarray]:
        """The fan's ray starts ``(num_rays, 3)`` and their spans (end - start) in the lidar link's frame."""
        return self._starts, self._spans

    def hit_points(self, fraction: np.ndarray, origin, rotation: np.ndarray) -> np.ndarray:
        """World hit points ``(num_rays, 3)`` of ``fraction`` along the fan from a link at ``origin``, ``rotation``."""
        return (self._starts + fraction[:, None] * self._spans) @ rotation.T + origin

    def corrupt(self, fraction: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """``fraction`` with this lidar's range noise and dropout, drawn from ``rng`` (noise, then dropout)."""
        span = self.max_range - self.min_range
        hit = fraction < 1.0
        if self.noise_std > 0.0:
            noisy = fraction + rng.normal(0.0, self.noise_std, self.num_rays) / span
            fraction = np.where(hit, np.clip(noisy, 0.0, 1.0 - 1e-6), fraction)
        if self.dropout > 0.0:
            fraction = np.where(rng.random(self.num_rays) < self.dropout, 1.0, fraction)
        return fraction
