"""The vehicle: the quarter car and the full car around the LFD, roads, comfort, design variables and the design search.

One sub-package for what puts the LFD into a car (the interfaces' layer below the command line):

* :mod:`~airspring.vehicle.parameters` -- the vehicle's parameters declared once (keys, units, defaults, bounds);
* :mod:`~airspring.vehicle.config` -- the ``[vehicle]`` table: a quarter car, or a full car of LFD files;
* :mod:`~airspring.vehicle.car` -- :class:`QuarterCar` and its static equilibrium;
* :mod:`~airspring.vehicle.full_car` -- :class:`FullCar`: heave, pitch and roll of a body on four LFDs;
* :mod:`~airspring.vehicle.road` -- road profiles (ISO 8608, sine, bump, measured);
* :mod:`~airspring.vehicle.comfort` -- ISO 2631-1 weightings and weighted rms;
* :mod:`~airspring.vehicle.dynamics` -- the quarter car on the road: ride, harmonic road response;
* :mod:`~airspring.vehicle.design`, :mod:`~airspring.vehicle.optimize` -- design variables and the search;
* :mod:`~airspring.vehicle.sensitivity` -- global (Sobol') sensitivity of a metric to values varied together.

The names of :mod:`~airspring.vehicle.dynamics` (``ride``, ``response``, ``RideResult``, ...) are also
available here, imported on first use.
"""

#: public name -> the module of this package that defines it (imported on first use)
_EXPORTS = {
    "QuarterCar": ".car",
    "settled_masses": ".car",
    "MIN_VOLUME_FRACTION": ".car",
    "STANDARD_GRAVITY": "..physics.constants",
    "load_quarter_car": ".config",
    "load_full_car": ".config",
    "load_vehicle": ".config",
    "FullCar": ".full_car",
    "Axle": ".full_car",
    **{
        name: ".dynamics"
        for name in (
            "ride",
            "RideResult",
            "response",
            "ResponseResult",
            "RIDE_OUTPUT_RATE",
            "RIDE_RTOL",
            "RIDE_METHOD",
            "ride_solver",
            "RESPONSE_SHOOTING_TOL",
            "first_harmonic",
            "linear_response",
            "RESPONSE_COLUMNS",
            "RideStopped",
            "MAX_RIDE_SAMPLES",
        )
    },
}

__all__ = list(_EXPORTS)


from .._exports import lazy_exports  # noqa: E402

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
