"""The ``own_state`` block of a vehicle group: what its trackers know of their own state."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from testbed.fields import Finite, NonNegFloat, PositiveFloat, StrictModel

_Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]


class ImuSpec(StrictModel):
    accel_noise: NonNegFloat = Field(0.0, description="accelerometer noise, std per sample and axis [m/s^2]")
    accel_bias: _Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0],
                              description="accelerometer bias, world frame; z is 0 on a vessel [m/s^2]")
    accel_bias_walk: PositiveFloat = Field(1e-3, description="the filter's bias random walk [m/s^2/sqrt(s)]")
    bias_prior: PositiveFloat = Field(0.2, description="the filter's initial bias std [m/s^2]")
    gyro_noise: NonNegFloat = Field(0.0, description="gyro noise, std per sample and axis [rad/s]")
    gyro_bias: _Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="gyro bias, body frame; a vessel "
                             "reads the yaw rate (z) only [rad/s]")
    delay: NonNegFloat = Field(0.0, description="IMU latency, a whole number of tracking periods [s]")


class FixSpec(StrictModel):
    rate: PositiveFloat = Field(50.0, description="position fixes per second, a whole number of physics steps "
                                                  "apart [Hz]")
    noise: PositiveFloat = Field(0.01, description="fix noise, std per axis [m]")


class OwnStateSpec(StrictModel):
    """truth: trackers read the simulator's state; estimate: an IMU and position fixes fused by a
    Kalman filter (docs/own-state.md)."""

    source: Literal["truth", "estimate"] = Field("truth", description="what the trackers use as their own state")
    imu: ImuSpec = Field(default_factory=lambda: ImuSpec(),
                       description="the IMU (accelerometer and gyro) read by the filter (source: estimate)")
    fixes: FixSpec = Field(default_factory=lambda: FixSpec(),
                           description="position fixes (motion capture or GNSS-like) fused by the filter")
