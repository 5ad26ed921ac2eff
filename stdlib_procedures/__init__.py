"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import (accel_static, imu_accel, imu_gyro, noise_allan, noise_psd,  # noqa: F401
               stats,
               stats_estimators, thermal)  # (registration)

PLANS = "plans"
