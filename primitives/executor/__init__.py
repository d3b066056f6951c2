"""MuJoCo + mink executor that performs motion primitives on both arms."""
