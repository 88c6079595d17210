"""The shared step loop (poromech.solving.stepping): what it makes of an integrator's step."""


def test_the_integrators_own_nan_arithmetic_is_not_an_error_under_a_strict_error_state():
    """A trial state's NaNs reach the integrator's own arithmetic (BDF's norms and
    differences), which is how it rejects the step; under the tests' error state
    (invalid='raise') that raised and failed a finite-volume protocol run at its switch,
    once in a whole-suite run. The step's result is still checked afterwards."""
    import numpy as np

    from poromech.solving import stepping

    class Trial:
        t, status, checked = 0.0, "running", True

        def step(self):
            np.subtract(np.inf, np.inf)  # the rejected trial's arithmetic
            self.t = 0.1

    class Record:
        def step(self, integrator, t_eval):
            self.reached = integrator.t

    record = Record()
    with np.errstate(invalid="raise"):
        stepping.step(Trial(), None, record, None)
    assert record.reached == 0.1
