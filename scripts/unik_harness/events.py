"""Scenario events as objects: what a run waits for, each with a name, a
condition over the state the tool observes, an optional deadline and an
action taken once when it is reached. A Scenario steps them over each new
observation; an event past its deadline raises EventMissed naming it (or
the first event it waits on that was not reached), so a run that needs
more time than the machine gives fails with the event it did not reach,
never with a bare wall-clock budget."""


class Event:
    """name: what is awaited, in words ("robot 2 killed after 40 team measurements").
    condition(state) -> bool; deadline_s: [s] of scenario time by which it
    must be reached (None: none); action(state): run once when reached;
    hold_s: [s] the condition must hold this long without a break; after:
    names of events that must be reached first (its condition is not asked
    before); final: reaching it ends the scenario; detail(state) -> str:
    what was observed, for the message when the deadline passes."""

    def __init__(self, name, condition, deadline_s=None, action=None, hold_s=0.0, after=(), final=False,
                 detail=None):
        self.name, self.condition, self.deadline_s, self.action = name, condition, deadline_s, action
        self.hold_s, self.after, self.final, self.detail = hold_s, tuple(after), final, detail

    def __repr__(self):
        return f"Event({self.name!r})"


class EventMissed(RuntimeError):
    """`event` passed its deadline; `unreached` is the event not reached (it or one it waits on)."""

    def __init__(self, event, unreached, now_s, detail=""):
        waits = "" if unreached is event else f" (before: {event.name})"
        super().__init__(f"at {now_s:.1f} s, past the deadline of {event.deadline_s:g} s: not reached: "
                         f"{unreached.name}{waits}{f'; {detail}' if detail else ''}")
        self.event, self.unreached, self.now_s = event, unreached, now_s


class Scenario:
    """Events stepped in their order over observations of a state that has
    `now` ([s] since the scenario started)."""

    def __init__(self, events):
        names = [e.name for e in events]
        if len(set(names)) != len(names):
            raise ValueError(f"events need distinct names: {names}")
        for e in events:
            unknown = [a for a in e.after if a not in names]
            if unknown:
                raise ValueError(f"{e.name!r} waits on unknown events {unknown}")
        self.events = list(events)
        self.reached = {}  # name -> [s] when reached
        self.finished = None  # the final event reached
        self._holding_since = {}

    def _unreached(self, event):
        """The first event `event` waits on (after, recursively) not reached, else event."""
        by_name = {e.name: e for e in self.events}
        for name in event.after:
            if name not in self.reached:
                return self._unreached(by_name[name])
        return event

    def pending(self):
        return [e for e in self.events if e.name not in self.reached]

    def step(self, state):
        """Asks every event not yet reached about `state`, in order; runs the
        actions of those reached; returns them. Raises EventMissed for an
        event past its deadline. Nothing more is reached after a final event."""
        now = state.now
        reached = []
        for e in self.events:
            if self.finished is not None:
                break
            if e.name in self.reached:
                continue
            ready = all(a in self.reached for a in e.after) and bool(e.condition(state))
            if ready and e.hold_s > 0:
                since = self._holding_since.setdefault(e.name, now)
                ready = now - since >= e.hold_s
            elif not ready:
                self._holding_since.pop(e.name, None)
            if ready:
                self.reached[e.name] = now
                if e.action is not None:
                    e.action(state)
                reached.append(e)
                if e.final:
                    self.finished = e
            elif e.deadline_s is not None and now > e.deadline_s:
                raise EventMissed(e, self._unreached(e), now, e.detail(state) if e.detail else "")
        return reached
