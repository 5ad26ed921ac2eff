"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import (accel_dynamic, accel_static, accel_vibration, imu_accel, imu_gyro,  # noqa: F401
               stats, thermal)  # (registration)

PLANS = "plans"
