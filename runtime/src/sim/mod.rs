//! The vehicle simulator: a 7-DOF in-wheel-motor EV plant, roads, courses, driver, scenarios, metrics.
