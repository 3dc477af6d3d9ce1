"""How a compiled integration ended (the status code every integrator returns), with NumPy-free names,
so that the Python drivers read it without importing the numba modules."""

STATUS_DONE = 0
STATUS_TERMINAL_EVENT = 1
STATUS_MAX_STEPS = 2
STATUS_STEP_TOO_SMALL = 3
STATUS_EVENT_BUFFER_FULL = 4
MAX_EVENTS = 8192  # events a single call records before it returns STATUS_EVENT_BUFFER_FULL

STATUS_TEXT = {
    STATUS_DONE: "succeeded",
    STATUS_MAX_STEPS: "stopped: maximum number of steps reached",
    STATUS_STEP_TOO_SMALL: "stopped: step size became too small",
}
