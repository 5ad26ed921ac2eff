"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). Importing it registers the estimators; ``PLANS`` is the folder
of its ``.itm`` plans."""

from . import accel_static, gyro_optical, gyro_rlg, imu_accel, imu_gyro, stats, thermal  # noqa: F401  (registration)

PLANS = "plans"
