"""The operator: prompts, confirmations, mounts and pauses, answered by a person or a policy.

Dry runs answer automatically (logged either way); driver runs ask a person. The question text
is plain text: a front end that renders markup (rich) must escape it (``[y/n]``, ``[r]esume``).
"""

from __future__ import annotations

from typing import Callable

from .errors import RunAborted

PAUSE_QUESTION = "paused before {where}: [r]esume or [a]bort? "


class Operator:
    """Prompts and confirmations: answered automatically in dry runs, logged either way.

    Parameters
    ----------
    interactive : bool
        Ask a person (driver runs); otherwise every prompt is answered automatically.
    assume_yes : bool
        With ``interactive``, still answer every prompt yes (``--yes``, unattended methods).
    ask : callable, optional
        ``ask(question) -> reply``; default :func:`input`.
    """

    def __init__(self, interactive: bool = False, assume_yes: bool = True,
                 ask: Callable[[str], str] | None = None) -> None:
        self.interactive, self.assume_yes = interactive, assume_yes
        self._ask = ask or input

    @property
    def policy(self) -> str:
        """``automatic``, ``assume-yes`` or ``interactive`` (recorded in the run start)."""
        if not self.interactive:
            return "automatic"
        return "assume-yes" if self.assume_yes else "interactive"

    def pause(self, where: str) -> str:
        """Ctrl-C at a safe point: ``resume`` or ``abort`` (always abort when unattended)."""
        if not self.interactive:
            return "abort"
        try:
            reply = self._ask(PAUSE_QUESTION.format(where=where)).strip().lower()
        except EOFError:
            return "abort"
        return "resume" if reply.startswith("r") else "abort"

    def answer(self, text: str, confirm: bool) -> str:
        """The answer to a prompt (``confirm``: a yes/no question; a no aborts the run)."""
        if not self.interactive or self.assume_yes:
            return "yes (automatic)" if confirm else "ok (automatic)"
        try:
            reply = self._ask(f"{text} [{'y/n' if confirm else 'Enter'}] ").strip()
        except EOFError:
            raise RunAborted(f"no operator to answer '{text}' (the console has no input; "
                             "use --yes for methods that allow unattended runs)") from None
        if confirm and reply.lower() not in ("y", "yes"):
            raise RunAborted(f"operator declined: {text}")
        return reply or "ok"
