"""mooring-gym: train, evaluate and compare agents that moor an inland cargo vessel.

Importing the package registers ``InlineMooring-v0`` with Gymnasium.
"""

from gymnasium.envs.registration import register, registry

from mooring_gym.berth import DEFAULT_PORT, MooringCriterion, PortLayout
from mooring_gym.disturbances import SCENARIOS, Disturbance, Scenario
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.governor import SurgeProfile
from mooring_gym.gusts import GUST_PRESETS, NO_GUSTS, STANDARD_GUSTS, GustModel
from mooring_gym.observation import ESTIMATE_FIELDS, OBSERVATION_FIELDS
from mooring_gym.plant import PAPER_PLANT, PLANT_PRESETS, REALISTIC_PLANT, PlantModel
from mooring_gym.rewards import RewardWeights
from mooring_gym.sensors import IDEAL_SENSORS, SENSOR_PRESETS, SensorModel
from mooring_gym.start import StartDistribution
from mooring_gym.task import CONTROL_DT, DEFAULT_MAX_DURATION, MAX_EPISODE_STEPS, PLANT_DT, Task
from mooring_gym.thrusters import PAPER_ACTUATORS, REALISTIC_ACTUATORS, ActuatorLimits
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED, VesselParams
from mooring_gym.wind import WindCoefficients

__version__ = "0.2.1"

ENV_ID = "InlineMooring-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="mooring_gym.envs.inline_mooring:InlineMooringEnv",
        vector_entry_point="mooring_gym.envs.vector:InlineMooringVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
        kwargs={"max_duration": DEFAULT_MAX_DURATION},
    )

__all__ = [
    "CONTROL_DT",
    "DEFAULT_PORT",
    "ENV_ID",
    "ESTIMATE_FIELDS",
    "GUST_PRESETS",
    "IDEAL_SENSORS",
    "KEMPENAAR_BALLAST",
    "KEMPENAAR_LOADED",
    "MAX_EPISODE_STEPS",
    "NO_GUSTS",
    "OBSERVATION_FIELDS",
    "PAPER_ACTUATORS",
    "PAPER_PLANT",
    "PLANT_DT",
    "PLANT_PRESETS",
    "REALISTIC_ACTUATORS",
    "REALISTIC_PLANT",
    "SCENARIOS",
    "SENSOR_PRESETS",
    "STANDARD_GUSTS",
    "ActuatorLimits",
    "Disturbance",
    "GustModel",
    "InlineMooringEnv",
    "MooringCriterion",
    "PlantModel",
    "PortLayout",
    "RewardWeights",
    "Scenario",
    "SensorModel",
    "StartDistribution",
    "SurgeProfile",
    "Task",
    "VesselParams",
    "WindCoefficients",
]
