"""One module per table; importing this package registers every table on ``Base.metadata``."""

from gyroqual.persistence.db import Base
from gyroqual.persistence.models.campaign import CAMPAIGN_STATUSES, Campaign
from gyroqual.persistence.models.datasheet_limit import DatasheetLimit
from gyroqual.persistence.models.dut import INPUT_AXES, Dut
from gyroqual.persistence.models.equipment import EQUIPMENT_KINDS, Equipment
from gyroqual.persistence.models.gyro_model import IEC_CATEGORIES, OUTPUT_KINDS, GyroModel
from gyroqual.persistence.models.lot import Lot
from gyroqual.persistence.models.plan_measurement import PlanMeasurement
from gyroqual.persistence.models.result import RESULT_STATUSES, ResultRow
from gyroqual.persistence.models.result_series import ResultSeriesRow
from gyroqual.persistence.models.run import RUN_FORMATS, RUN_STATUSES, Run
from gyroqual.persistence.models.run_channel import RunChannel
from gyroqual.persistence.models.run_equipment import RunEquipment
from gyroqual.persistence.models.run_import_profile import ImportProfileRow
from gyroqual.persistence.models.station import Station
from gyroqual.persistence.models.test_plan import TestPlan
from gyroqual.persistence.models.verdict import DECISION_RULES, VERDICT_VALUES, VerdictRow

__all__ = [
    "CAMPAIGN_STATUSES",
    "DECISION_RULES",
    "EQUIPMENT_KINDS",
    "IEC_CATEGORIES",
    "INPUT_AXES",
    "OUTPUT_KINDS",
    "RESULT_STATUSES",
    "RUN_FORMATS",
    "RUN_STATUSES",
    "VERDICT_VALUES",
    "Base",
    "Campaign",
    "DatasheetLimit",
    "Dut",
    "Equipment",
    "GyroModel",
    "ImportProfileRow",
    "Lot",
    "PlanMeasurement",
    "ResultRow",
    "ResultSeriesRow",
    "Run",
    "RunChannel",
    "RunEquipment",
    "Station",
    "TestPlan",
    "VerdictRow",
]
