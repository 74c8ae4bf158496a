"""One router per resource (live, health; jobs when its module is present)."""
