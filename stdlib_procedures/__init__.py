"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import (  # noqa: F401  (registration)
    accel_centrifuge, accel_dynamic, accel_emc, accel_static, accel_vibration, gyro_dtg, gyro_floated,
    gyro_hysteresis, gyro_optical, gyro_rate, gyro_rate_runs, gyro_threshold, gyro_rlg, imu_accel, imu_gdrift,
    imu_gyro, imu_scalar, noise_allan, noise_psd, stats, stats_estimators, thermal)

PLANS = "plans"
