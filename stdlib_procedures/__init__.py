"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import (accel_static, gyro_dtg, imu_accel, imu_gdrift, imu_gyro,  # noqa: F401
               imu_scalar, noise_allan, noise_psd, stats, stats_estimators, thermal)

PLANS = "plans"
