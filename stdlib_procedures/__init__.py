"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import (accel_static, imu_accel, imu_gdrift, imu_gyro, imu_scalar,  # noqa: F401
               noise_allan, noise_psd, stats, stats_estimators, thermal)  # (registration)

PLANS = "plans"
