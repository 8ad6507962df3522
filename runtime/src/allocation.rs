//! Torque allocation (paper eqs 8–17): the bounded weighted-least-squares active-set solver.
