"""A :class:`~unimanip.agent.language.ir.Command` over the SOSG to ops, or a refusal.

Each reference is resolved to nodes as its quantifier says: ``the`` must name exactly
one (else "ambiguous", with the candidates and what tells them apart), ``a`` chooses
one and the plan says which (the one nearest the robot: the shortest reach), ``all`` at
least one, ``both`` / ``the N`` exactly that many. Sets expand into ordered
pick-and-place units (:func:`stack_order` for a stack; one per object for a
correspondence), each built by the skill library (:mod:`unimanip.tools.skills`) with
the robot's own limits, so the motion is the one any brain's skill call gets.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from unimanip.agent.language.ir import (Action, Command, Correspondence, Destination,
                                        Quantifier, Ref, Step)
from unimanip.agent.language.parser import STATE_WORDS, concrete_noun
from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import SOSG, Node, Role
from unimanip.perception.grounding import seen_of
from unimanip.tools.regions import REGIONS, default_workspace, in_region, region_centre
from unimanip.tools.skills.drawer import drawer_ops, handle_of
from unimanip.tools.skills.insert import insert_ops
from unimanip.tools.skills.ops import grasp_op, release_op, resolve_relation
from unimanip.tools.skills.pour import pour_grasp_op, pour_ops
from unimanip.tools.skills.press import press_ops
from unimanip.perception.lexicon import default_lexicon, get_wordnet
from unimanip.perception.query import (Ambiguous, Match, NotFound, QueryError, _singular,
                                       parse_query, resolve, select)

LIGHT_WORDS = ("light", "lights", "lamp", "led", "led light", "leds", "bulb")
"""What "turn on the ..." may name that is switched by a button rather than grasped."""


class Refusal(Exception):
    """The command cannot be done on this scene graph; ``missing``: phrases that matched
    nothing (the agent may look again), ``kind``: ``not_found``, ``ambiguous``,
    ``impossible`` or ``pronoun`` ("it" with nothing before it)."""

    def __init__(self, message: str, kind: str = "impossible",
                 missing: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.kind = kind
        self.missing = list(missing)


@dataclass
class Compiled:
    ops: list[Op]
    notes: list[str] = field(default_factory=list)
    """What the plan chose and why ("a gray bowl: bowl_2, the nearer of bowl_1, bowl_2")."""


@dataclass
class _Mention:
    nodes: list[Node]
    role: str  # "object" | "dest" | "anchor"


class _Compiler:
    def __init__(self, sosg: SOSG, gripper_max_width_m: float, limits=None,
                 workspace=None) -> None:
        self.sosg = sosg
        self.workspace = workspace
        self.nodes = {n.id: n for n in sosg.nodes()}
        self.seen = [seen_of(n) for n in self.nodes.values()]
        self.width = gripper_max_width_m
        self.limits = limits
        self.lex = default_lexicon()
        self.mentions: list[_Mention] = []
        self.phrases: list[tuple[str, str]] = []
        """(role, phrase) of every phrase read so far, for "one" anaphora."""
        self.notes: list[str] = []
        self.origin: dict[str, np.ndarray] = {n.id: n.position_m.copy() for n in self.nodes.values()}
        self.held: Optional[str] = None
        self.ops: list[Op] = []

    # -- references ------------------------------------------------------------------

    def nodes_of(self, ref: Ref, role: str, step: Step, avoid: Sequence[Node] = ()) -> list[Node]:
        if ref.union:
            out: list[Node] = []
            for part in ref.union:
                out += [n for n in self.nodes_of(part, role, step, avoid) if n not in out]
            return out
        if ref.quantifier is Quantifier.IT:
            return self._pronoun(ref, role, _fits_action(step.action) if role == "object" else None)
        words = ref.phrase.split()
        state = next((STATE_WORDS[w] for w in words if w in STATE_WORDS), None)
        other = any(w in ("other", "another") for w in words)
        bare = " ".join(w for w in words if w not in STATE_WORDS and w not in ("other", "another"))
        phrase = self._bind_pronouns(self._one_anaphora(bare, role))
        self.phrases.append((role, phrase))
        if ref.quantifier is Quantifier.THE and not ref.exclude and ref.same_colour_as is None \
                and state is None and not other:
            return [self._the(phrase, ref)]
        items = self._select(phrase, ref, role)
        if state is not None:
            # "the open drawer": what perception saw of its handle's state.
            items = [n for n in items if handle_of(n) is not None and
                     handle_of(n).state == state]
        if other:
            # "the other one": not the one(s) already named.
            named = {n.id for m in self.mentions for n in m.nodes}
            items = [n for n in items if n.id not in named]
        for ex in ref.exclude:
            if ex.phrase.split()[-1:] in (["one"], ["ones"]):
                # "any bowl except the middle one": "one" is this reference's noun.
                ex = Ref(self._one_anaphora_from(ex.phrase, phrase), ex.quantifier, text=ex.text)
            gone = {n.id for n in self._excluded(ex)}
            items = [n for n in items if n.id not in gone]
        if ref.same_colour_as is not None:
            anchor = self.nodes_of(ref.same_colour_as, "anchor", step)[0]
            self.mentions.append(_Mention([anchor], "anchor"))
            items = [n for n in items if n.id != anchor.id and
                     self.lex.colour_similarity(anchor.physical.colour, n.physical.colour) >= 1.0]
        avoid_ids = {n.id for n in avoid}
        items = [n for n in items if n.id not in avoid_ids]
        what = ref.text or ref.phrase or "everything"
        if not items:
            raise Refusal(f"nothing is {what!r} here: seen {self._seen_list()}", "not_found",
                          [ref.phrase] if ref.phrase else [])
        if ref.quantifier is Quantifier.THE:
            if len(items) > 1:
                raise Refusal(f"{what!r} is ambiguous: {len(items)} fit "
                              f"({', '.join(n.id for n in items)}); say which", "ambiguous")
            return items
        self._check_one_colour(phrase, items, ref)
        if ref.quantifier is Quantifier.COUNT and len(items) != ref.count:
            kind = "ambiguous" if len(items) > ref.count else "not_found"
            raise Refusal(f"{what!r} asks for {ref.count}, but {len(items)} fit "
                          f"({', '.join(n.id for n in items)})", kind)
        if ref.quantifier is Quantifier.A:
            chosen = min(items, key=lambda n: float(np.hypot(*n.position_m[:2])))
            if len(items) > 1:
                self.notes.append(f"{what!r}: chose {chosen.id}, the nearest to the robot of "
                                  f"{', '.join(n.id for n in items)}")
            return [chosen]
        return items

    def _check_compound(self, phrase: str, ref: Ref) -> None:
        """A compound noun ("pen holder", "olive block") must name a kind seen or known
        as a whole; resolving it by its head alone would drop the first word."""
        try:
            q = parse_query(phrase, self.lex)
        except QueryError:
            return
        while q is not None:
            words = q.noun.split()
            if len(words) > 1 and " of " not in q.noun and not re.fullmatch(r"[a-z]+ \d+", q.noun):
                m = self.lex.resolve_noun(q.noun, use_embedder=False)
                seen = {" ".join(_singular(w) for w in n.category.split()) for n in self.nodes.values()}
                whole = " ".join(_singular(w) for w in words)
                if m.how == "head" and whole not in seen and _names_a_kind(words[:-1]):
                    raise Refusal(f"{ref.text!r}: no {q.noun} seen (the {words[-1]}s seen are "
                                  "not that kind)", "not_found", [q.noun])
                if m.how == "head" and whole not in seen:
                    raise Refusal(f"in {ref.text!r}: I do not know what {' '.join(words[:-1])!r} "
                                  f"means for a {words[-1]} (I can tell objects apart by kind, "
                                  "colour, size and position); rephrase without it", "unknown_words")
            q = q.spatial.anchor if q.spatial is not None else None

    def _check_one_colour(self, phrase: str, items: list[Node], ref: Ref) -> None:
        """Objects picked by a colour word must look alike: two "azure" blocks whose
        measured hues lie far apart (a cyan one and a blue one the namer put in one
        bin) are not both what "the cyan blocks" means -- ask, never move the wrong one."""
        try:
            q = parse_query(phrase, self.lex)
        except QueryError:
            return
        if q.colour is None or len(items) < 2:
            return
        hues = {n.id: _hue_deg(n.physical.rgb) for n in items}
        known = {k: h for k, h in hues.items() if h is not None}
        if len(known) < 2:
            return
        spread = max(_hue_gap(a, b) for a in known.values() for b in known.values())
        if spread > SAME_COLOUR_HUE_DEG:
            listing = ", ".join(f"{k} (hue {h:.0f} deg)" for k, h in sorted(known.items()))
            raise Refusal(f"{ref.text!r} is ambiguous: what I see as {q.colour} covers shades "
                          f"{spread:.0f} degrees of hue apart ({listing}); say which",
                          "ambiguous")

    def _the(self, phrase: str, ref: Ref) -> Node:
        self._check_compound(phrase, ref)
        try:
            res = resolve(phrase, self.seen, self.lex)
        except QueryError as exc:
            raise Refusal(f"cannot read {ref.text!r}: {exc}") from None
        if isinstance(res, Match):
            return self.nodes[res.seen.id]
        if isinstance(res, Ambiguous):
            # "pick up the red block, then put the block in the drawer": a definite that
            # fits several objects but only one already named means that one.
            tied = {s.id for s in res.candidates}
            for m in reversed(self.mentions):
                named = [n for n in m.nodes if n.id in tied]
                if named:
                    if len(named) == 1:
                        self.notes.append(f"{ref.text!r}: {named[0].id}, the one named before")
                        return named[0]
                    break
            raise Refusal(f"{ref.text or phrase!r} is ambiguous: {res.why}", "ambiguous")
        if " of " in phrase:
            # "the slot of the pink box", "the handle of the drawer": the part's owner.
            owner = resolve(phrase.split(" of ", 1)[1], self.seen, self.lex)
            if isinstance(owner, Match):
                return self.nodes[owner.seen.id]
        raise Refusal(f"{ref.text or phrase!r}: {res.message}", "not_found", [ref.text or phrase])

    def _select(self, phrase: str, ref: Ref, role: str) -> list[Node]:
        if not phrase or phrase in ("objects", "things", "items", "ones", "object", "thing"):
            return [n for n in self.nodes.values() if n.role is Role.MANIPULATABLE]
        self._check_compound(phrase, ref)
        try:
            res = select(phrase, self.seen, self.lex)
        except QueryError as exc:
            raise Refusal(f"cannot read {ref.text!r}: {exc}") from None
        if isinstance(res, NotFound):
            raise Refusal(f"{ref.text or phrase!r}: {res.message}", "not_found", [ref.text or phrase])
        if isinstance(res, Ambiguous):
            raise Refusal(f"{ref.text or phrase!r} is ambiguous: {res.why}", "ambiguous")
        return [self.nodes[s.id] for s in res.items]

    def _excluded(self, ex: Ref) -> list[Node]:
        if ex.quantifier is Quantifier.IT:
            return self._pronoun(ex, "object")
        try:
            res = select(self._bind_pronouns(ex.phrase), self.seen, self.lex)
        except QueryError:
            return []
        return [self.nodes[s.id] for s in res.items] if hasattr(res, "items") else \
            [self.nodes[s.id] for s in getattr(res, "candidates", [])]

    def _pronoun(self, ref: Ref, role: str, want=None) -> list[Node]:
        """"it" / "them": the previous step's objects; as a destination, the latest
        mention that is not what this step moves; "the same bowl": the latest mention
        of a bowl."""
        if ref.phrase not in ("it", "them", "that", "this", "those", "these", "that one",
                              "this one", "it all", "there"):
            for m in reversed(self.mentions):
                fit = [n for n in m.nodes if self._fits(ref.phrase, n)]
                if fit:
                    return fit[:1]
            raise Refusal(f"{ref.text!r}: no {ref.phrase} was named before", "not_found",
                          [ref.phrase])
        pool = self.mentions
        if ref.phrase == "there":
            for m in reversed(pool):
                if m.role == "dest":
                    return m.nodes[:1]
            raise Refusal(f"{ref.text!r}: no place was named before", "pronoun")
        if want is not None:
            # "open the drawer, put the apple in it, then close it": the latest mention
            # the action can apply to.
            for m in reversed(pool):
                fit = [n for n in m.nodes if want(n)]
                if fit:
                    return fit
        if role == "dest":
            current = self.mentions[-1].nodes if self.mentions and \
                self.mentions[-1].role == "object" else []
            for m in reversed(pool[:-1] if current else pool):
                if m.nodes and not set(n.id for n in m.nodes) & set(n.id for n in current):
                    return m.nodes[:1]
        else:
            for m in reversed(pool):
                if m.role == "object":
                    return m.nodes
        raise Refusal(f"{ref.text!r} refers to nothing before it", "pronoun")

    def _one_anaphora_from(self, phrase: str, antecedent: str) -> str:
        try:
            q = parse_query(antecedent, self.lex)
        except QueryError:
            return phrase
        words = phrase.split()[:-1]
        return " ".join(words + [q.noun]) if q.noun else phrase

    def _one_anaphora(self, phrase: str, role: str) -> str:
        """"the right one", "the blue one": "one" stands for the noun of the previous
        phrase of the same role ("put the left red cube in the bowl and the right one in
        the basket": the right red cube)."""
        words = phrase.split()
        if not words or words[-1] not in ("one", "ones"):
            return phrase
        prev = next((p for r, p in reversed(self.phrases) if r == role), None) or \
            next((p for r, p in reversed(self.phrases)), None)
        if prev is None:
            return phrase
        try:
            q = parse_query(prev, self.lex)
        except QueryError:
            return phrase
        if not q.noun:
            return phrase
        new = words[:-1]
        has_colour = any(self.lex.normalise_colour(w) for w in new)
        colour = [q.colour] if q.colour and not has_colour else []
        return " ".join(new + colour + [q.noun])

    def _fits(self, phrase: str, node: Node) -> bool:
        try:
            res = select(phrase, [seen_of(node)], self.lex)
        except QueryError:
            return False
        return hasattr(res, "items") and bool(res.items)

    def _bind_pronouns(self, phrase: str) -> str:
        """"the object east of it": "it" bound to the previous object's node id."""
        if not re.search(r"\b(?:it|them)\b", phrase):
            return phrase
        prev = next((m.nodes for m in reversed(self.mentions) if m.role == "object"), None)
        if not prev:
            raise Refusal(f"'{phrase}': 'it' refers to nothing before it", "pronoun")
        return re.sub(r"\b(?:it|them)\b", prev[0].id, phrase)

    def _seen_list(self) -> str:
        return ", ".join(self.nodes) or "nothing"

    # -- steps -------------------------------------------------------------------------

    def step(self, step: Step) -> None:
        """Compile one step; of several readings, the one the scene allows."""
        if not step.alternatives:
            return self._step(step)
        done, first_error = [], None
        for reading in (step, *step.alternatives):
            mark = (len(self.ops), self.held, len(self.mentions), len(self.notes))
            try:
                self._step(reading)
            except Refusal as exc:
                # Of readings that all fail, say what is missing if one lacks only that.
                if first_error is None or (exc.kind == "not_found" and first_error.kind != "not_found"):
                    first_error = exc
            else:
                done.append((reading, [o.text() for o in self.ops[mark[0]:]]))
            del self.ops[mark[0]:], self.mentions[mark[2]:], self.notes[mark[3]:]
            self.held = mark[1]
        plans = {tuple(p) for _, p in done}
        if not done:
            raise first_error
        if len(plans) > 1:
            ways = " or ".join(f"'{r.objects.text}' {r.destination.relation.replace('_', ' ')} "
                               f"'{(r.destination.ref.text if r.destination.ref else r.destination.region)}'"
                               for r, _ in done)
            raise Refusal(f"{step.text!r} reads two ways here: {ways}; say which", "ambiguous")
        self._step(done[0][0])

    def _step(self, step: Step) -> None:
        a = step.action
        if a in (Action.TURN_ON, Action.TURN_OFF):
            return self._switch(step)
        if a is Action.UNSTACK and step.objects.phrase in ("tower", "stack", "pile", "towers",
                                                             "stacks"):
            # "unstack the tower": every object resting on another, and what they rest on.
            objects = [n for n in self.nodes.values()
                       if any(_rests_on(n, m) or _rests_on(m, n) for m in self.nodes.values()
                              if m.id != n.id)]
        else:
            objects = self.nodes_of(step.objects, "object", step)
        self.mentions.append(_Mention(objects, "object"))
        if a in (Action.PRESS, Action.PUSH, Action.PULL, Action.OPEN, Action.CLOSE):
            for n in objects:
                self._operate(a, n, step)
            return
        if a is Action.FIND:
            for n in objects:
                x, y = n.position_m[:2]
                self.notes.append(f"{n.id} is at ({x:.2f}, {y:.2f}) m")
            return
        if a is Action.PICK:
            if len(objects) > 1:
                raise Refusal(f"{step.text!r}: the gripper holds one object at a time "
                              f"({len(objects)} named: {', '.join(n.id for n in objects)}); "
                              "say where to put them")
            self._grasp(objects[0], step)
            return
        if a is Action.PUT_BACK:
            for n in objects:
                self._put_back(n, step)
            return
        if a is Action.UNSTACK:
            return self._unstack(objects, step)
        if a is Action.STACK:
            return self._stack(objects, step)
        dest = step.destination
        if dest is None:
            raise Refusal(f"{step.text!r}: where to?")
        if dest.correspondence is not None:
            return self._correspond(objects, dest, step)
        if dest.relation == "at":
            if step.objects.plural and dest.region and dest.region in REGIONS:
                objects = self._not_there_yet(objects, dest.region)
            return self._place_at(objects, dest, step)
        target = self.nodes_of(dest.ref, "dest", step, avoid=())[0]
        self.mentions.append(_Mention([target], "dest"))
        movers = [n for n in objects if n.id != target.id]
        if step.objects.plural and a is Action.PLACE:
            # "put all the blocks in the bowl": those already in it stay (a replan after a
            # miss starts from the scene as it is now).
            there = [n for n in movers if any(r.value in ("in", "on") for r in
                                              self.sosg.relation_between(n.id, target.id))]
            if there and len(there) < len(movers):
                self.notes.append(f"already {dest.relation} {target.id}: "
                                  + ", ".join(n.id for n in there))
                movers = [n for n in movers if n not in there]
        if not movers:
            raise Refusal(f"{step.text!r}: {target.id} cannot go {dest.relation} itself")
        if len(movers) < len(objects):
            self.notes.append(f"{target.id} is the destination, so it is not moved")
        for n in movers:
            if a is Action.INSERT:
                self._insert(n, target, step)
            elif a is Action.POUR:
                self._pour(n, target, step)
            else:
                self._place(n, target, dest, step)

    # -- builders ----------------------------------------------------------------------

    def _check_grasp(self, n: Node) -> None:
        if n.role is not Role.MANIPULATABLE and n.role is not Role.CONTAINER:
            raise Refusal(f"{n.id} is a {n.role.value} object: it is operated in place, not "
                          "picked up")
        if n.kinematic.aperture_m > self.width:
            raise Refusal(f"{n.id} is {n.kinematic.aperture_m * 100:.0f} cm across; the "
                          f"gripper opens to {self.width * 100:.0f} cm", "impossible")

    def _grasp(self, n: Node, step: Step, pour: bool = False) -> None:

        if self.held == n.id:
            return
        self._check_grasp(n)
        self.ops.append(self._pour_grasp(n) if pour else grasp_op(n, why=f"pick up {n.id}"))
        self.held = n.id

    def _pour_grasp(self, n: Node) -> Op:
        return pour_grasp_op(n, self.limits) if self.limits is not None else pour_grasp_op(n)

    def _place(self, n: Node, target: Node, dest: Destination, step: Step) -> None:

        self._grasp(n, step)
        rel = dest.relation
        if rel in ("to", "in", "on"):
            rel = resolve_relation(rel, target)
        extra = {}
        if dest.distance_m is not None:
            extra["distance_m"] = round(float(dest.distance_m), 4)
        self.ops.append(release_op(n, target, rel, why=f"put {n.id} {rel.replace('_', ' ')} "
                                                       f"{target.id}", **extra))
        self.held = None

    def _not_there_yet(self, objects: list[Node], region: str) -> list[Node]:
        """Of a set going to a region, those not already in it (all, if all are)."""

        there = [n for n in objects if in_region(n.position_m[:2], region, self.workspace)]
        if there and len(there) < len(objects):
            self.notes.append(f"already in the {region.replace('_', ' ')}: "
                              + ", ".join(n.id for n in there))
            return [n for n in objects if n not in there]
        return objects

    def _place_at(self, objects: list[Node], dest: Destination, step: Step) -> None:
        region = dest.region or "center"
        if region.startswith("distinct:"):
            # "in different corners": one region each, the nearest one still free.
            cells = CORNERS if region.endswith("corners") else SIDES
            if len(objects) > len(cells):
                raise Refusal(f"{step.text!r}: {len(objects)} objects, {len(cells)} "
                              f"{region.split(':')[1]}")
            free = list(cells)
            for n in objects:
                cell = min(free, key=lambda c: float(np.linalg.norm(
                    region_centre(c, self.workspace) - n.position_m[:2])))
                free.remove(cell)
                self._place_at([n], Destination("at", region=cell), step)
            return
        if region.startswith("corner:"):
            anchor = self.nodes_of(dest.ref, "anchor", step)[0]
            self.mentions.append(_Mention([anchor], "anchor"))
            region = corner_by(anchor.position_m[:2], region.split(":")[1], self.workspace)
            self.notes.append(f"the corner {dest.region.split(':')[1]} to {anchor.id}: {region}")
        for n in objects:
            self._grasp(n, step)
            self.ops.append(Op(tool="move_to", args={"release": True, "region": region},
                               expect=[Expect(kind=ExpectKind.AT, subject=n.id, region=region),
                                       Expect(kind=ExpectKind.RELEASED)],
                               why=f"put {n.id} in the {region.replace('_', ' ')} of the table"))
            self.held = None

    def _insert(self, n: Node, target: Node, step: Step) -> None:

        self._grasp(n, step)
        self.ops += insert_ops(n, target)
        self.held = None

    def _pour(self, n: Node, target: Node, step: Step) -> None:

        self._grasp(n, step, pour=True)
        self.ops += pour_ops(n, target, self.limits) if self.limits is not None else \
            pour_ops(n, target)

    def _operate(self, a: Action, n: Node, step: Step) -> None:

        if self.held is not None:
            raise Refusal(f"{step.text!r}: the gripper still holds {self.held}")
        is_button = n.role is Role.FIXTURE or "button" in n.category
        if a in (Action.PUSH, Action.PULL) and step.destination is not None:
            raise Refusal(f"{step.text!r}: pushing or pulling {n.id} somewhere is not something "
                          "the rule brain plans (it opens and closes drawers and presses buttons)")
        if a is Action.PUSH and handle_of(n) is not None:
            a = Action.CLOSE
        if a is Action.PULL and handle_of(n) is not None:
            a = Action.OPEN
        if a in (Action.PRESS, Action.PUSH):
            if not is_button:
                raise Refusal(f"{step.text!r}: {n.id} is not a button; pushing objects along "
                              "the table is not something the rule brain plans")
            self.ops += press_ops(n, self.limits) if self.limits is not None else press_ops(n)
            return
        if a in (Action.OPEN, Action.CLOSE):
            if handle_of(n) is None:
                raise Refusal(f"{step.text!r}: {n.id} has no handle seen to {a.value} it by")
            self.ops += drawer_ops(n, a.value)
            return
        raise Refusal(f"{step.text!r}: cannot {a.value} {n.id}")

    def _switch(self, step: Step) -> None:
        """"turn on the led light": press the switch that works it. The light itself is
        not something to grasp; the button is the one switch seen (several: ask)."""
        phrase = re.sub(r"^(?:the|a|an)\s+", "", step.objects.phrase)
        if phrase not in LIGHT_WORDS and not any(phrase.endswith(w) for w in LIGHT_WORDS):
            objects = self.nodes_of(step.objects, "object", step)
            for n in objects:
                self._operate(Action.PRESS, n, step)
            return
        buttons = [n for n in self.nodes.values() if "button" in n.category or
                   n.category in ("switch",)]
        if not buttons:
            raise Refusal(f"{step.text!r}: no button or switch seen to turn the "
                          f"{phrase} {'on' if step.action is Action.TURN_ON else 'off'}",
                          "not_found", ["button"])
        said = [b for b in buttons if any(w in b.semantic.context.lower() for w in LIGHT_WORDS)]
        if said:
            # What a button says it switches (its description) decides which light.
            key = [w for w in phrase.split() if w not in ("light", "lights", "the")] or ["light"]
            buttons = [b for b in said if all(w in b.semantic.context.lower() for w in key)]
            if not buttons:
                raise Refusal(f"{step.text!r}: no switch seen for the {phrase} (the buttons "
                              "work: " + "; ".join(f"{b.id}: {b.semantic.context}" for b in said)
                              + ")", "not_found", [phrase])
        if len(buttons) > 1:
            raise Refusal(f"{step.text!r} is ambiguous: {len(buttons)} buttons "
                          f"({', '.join(n.id for n in buttons)}); say which one works the "
                          f"{phrase}", "ambiguous")
        self.notes.append(f"the {phrase} is switched by {buttons[0].id}, the one button seen")
        self.mentions.append(_Mention(buttons, "object"))
        self._operate(Action.PRESS, buttons[0], step)

    def _put_back(self, n: Node, step: Step) -> None:
        """Back where it was when the command began: into the container it was in, else
        on that spot of the table. Grasped again first if it was already let go."""
        moved = any(o.args.get("release") for o in self.ops) or self.held == n.id
        if not moved:
            raise Refusal(f"{step.text!r}: {n.id} has not been moved in this command, so "
                          "there is no 'back' to put it to")
        self._grasp(n, step)
        home = self._home(n)
        if home is not None:
            rel = resolve_relation("in", home)
            self.ops.append(release_op(n, home, rel, why=f"put {n.id} back {rel} {home.id}"))
            self.held = None
            return
        x, y = (float(v) for v in self.origin[n.id][:2])
        self.ops.append(Op(tool="move_to", args={"release": True, "point_m": [round(x, 4),
                                                                              round(y, 4)]},
                           expect=[Expect(kind=ExpectKind.AT, subject=n.id, point_m=(x, y)),
                                   Expect(kind=ExpectKind.RELEASED)],
                           why=f"put {n.id} back where it was"))
        self.held = None

    def _home(self, n: Node) -> Optional[Node]:
        """The container or surface ``n`` rested in or on when the command began."""
        for rel in ("in", "on"):
            for m in self.nodes.values():
                if m.id != n.id and m.role in (Role.CONTAINER, Role.SUPPORT) and \
                        any(r.value == rel for r in self.sosg.relation_between(n.id, m.id)):
                    return m
        return None

    def _stack(self, objects: list[Node], step: Step) -> None:

        base: Optional[Node] = None
        if step.destination is not None and step.destination.relation == "at":
            # "stack all the blocks on the top right corner": the base goes there first.
            order = stack_order(objects)
            self._place_at(order[:1], step.destination, step)
            return self._stack(order, Step(Action.STACK, step.objects, None, step.text, step.verb))
        if step.destination is not None and step.destination.ref is not None:
            base = self.nodes_of(step.destination.ref, "dest", step)[0]
            self.mentions.append(_Mention([base], "dest"))
        blocks = [n for n in objects if base is None or n.id != base.id]
        order = stack_order(blocks)
        if base is None:
            if len(order) < 2:
                raise Refusal(f"{step.text!r}: a stack needs two objects at least; "
                              f"{len(order)} named")
            base, order = order[0], order[1:]
        self.notes.append(f"stack: {base.id} at the bottom, then " + ", ".join(n.id for n in order)
                          + " (widest first)")
        below = base
        for k, n in enumerate(order, 1):
            self._grasp(n, step)
            self.ops.append(release_op(n, below, "on", why=f"stack {k}/{len(order)}: {n.id} on "
                                                          f"{below.id}"))
            self.held = None
            below = n

    def _unstack(self, objects: list[Node], step: Step) -> None:

        others = [m for m in self.nodes.values()]
        on_top = [n for n in objects if any(_rests_on(n, m) for m in others if m.id != n.id)]
        if not on_top:
            raise Refusal(f"{step.text!r}: nothing named rests on another object")
        # The stack's base: follow what the top block rests on down to the table.
        bottom = max(on_top, key=lambda n: float(n.position_m[2]))
        while True:
            under = [m for m in others if m.id != bottom.id and _rests_on(bottom, m)]
            if not under:
                break
            bottom = under[0]
        for n in sorted(on_top, key=lambda n: -float(n.position_m[2])):
            self._grasp(n, step)
            self.ops.append(release_op(n, bottom, "near", why=f"unstack {n.id}"))
            self.held = None

    def _correspond(self, objects: list[Node], dest: Destination, step: Step) -> None:
        targets = self._select(dest.ref.phrase, dest.ref, "dest")
        movers = [n for n in objects if n.id not in {t.id for t in targets}]
        pairs: list[tuple[Node, Node]] = []
        used: set[str] = set()
        same = dest.correspondence is Correspondence.SAME_COLOUR
        for n in movers:
            fit = [t for t in targets if
                   (self.lex.colour_similarity(n.physical.colour, t.physical.colour) >= 1.0) == same
                   and (same or t.id not in used)]
            if not fit:
                self.notes.append(f"{n.id} ({n.physical.colour}): no "
                                  f"{'matching' if same else 'other-coloured'} {dest.ref.phrase}")
                continue
            t = min(fit, key=lambda t: float(np.linalg.norm(t.position_m[:2] - n.position_m[:2])))
            used.add(t.id)
            pairs.append((n, t))
        if not pairs:
            raise Refusal(f"{step.text!r}: no {dest.ref.phrase} "
                          f"{'matches' if same else 'differs from'} the colour of "
                          + ", ".join(f"{n.id} ({n.physical.colour})" for n in movers),
                          "not_found")
        self.mentions.append(_Mention([t for _, t in pairs], "dest"))
        for n, t in pairs:
            self._place(n, t, Destination(dest.relation, None), step)


def _names_a_kind(words: Sequence[str]) -> bool:
    """Whether the words before a noun make a kind of it ("sliding cabinet", "olive
    bowl" as a bowl for olives?) rather than a property: a gerund, or a concrete noun
    as WordNet's most frequent sense -- and not a colour word."""

    wn = get_wordnet("noun")
    return wn is not None and all(w.endswith("ing") or concrete_noun(w, wn) for w in words)


def _fits_action(action: Action):
    """What "it" can be for an action: a drawer for open/close, a button for press."""

    if action in (Action.OPEN, Action.CLOSE, Action.PULL):
        return lambda n: handle_of(n) is not None
    if action in (Action.PRESS, Action.PUSH):
        return lambda n: n.role is Role.FIXTURE or "button" in n.category
    return None


def merge_pick_and_place(steps: Sequence[Step]) -> list[Step]:
    """"pick up all the blocks left of the bowl and place them on the bottom side": a pick
    whose objects the next step moves ("it", "them") is that step's grasp, so the two are
    one pick-and-place per object (the gripper holds one object at a time)."""
    out: list[Step] = []
    for s in steps:
        prev = out[-1] if out else None
        if prev is not None and prev.action is Action.PICK and s.action in (
                Action.PLACE, Action.INSERT, Action.POUR, Action.STACK) and \
                s.objects.quantifier is Quantifier.IT and \
                s.objects.phrase in ("it", "them", "those", "these", "that", "this"):
            out[-1] = Step(s.action, prev.objects, s.destination, f"{prev.text}, {s.text}",
                           s.verb, s.verb_note or prev.verb_note, s.alternatives)
            continue
        out.append(s)
    return out


SAME_COLOUR_HUE_DEG = 25.0
"""Largest hue difference among objects a colour word picks out together. Colours people
name apart lie further apart than this: the XKCD survey swatches of the perception
palette (``perception/colour.py``) put red, orange and yellow at 0, 27 and 60 degrees
(HSV hue) and blue at 223, and CSS/X11 cyan (#00FFFF) is at 180. Shading changes a
surface's lightness, not its hue, so one colour under one light stays well inside."""
CHROMA_MIN = 0.15
"""Below this saturation (HSV) a colour has no meaningful hue (greys, whites, blacks)."""


def _hue_deg(rgb) -> Optional[float]:
    """HSV hue of an sRGB colour (0-255), degrees, or None for a grey."""
    import colorsys

    r, g, b = (float(v) / 255.0 for v in np.asarray(rgb, dtype=float)[:3])
    h, s_, v = colorsys.rgb_to_hsv(r, g, b)
    return None if s_ < CHROMA_MIN or v < 0.1 else 360.0 * h


def _hue_gap(a: float, b: float) -> float:
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def _rests_on(top: Node, below: Node) -> bool:
    d = float(np.linalg.norm(top.position_m[:2] - below.position_m[:2]))
    r = float(max(below.kinematic.extents_m[:2])) / 2
    gap = (top.position_m[2] - top.kinematic.extents_m[2] / 2) - \
        (below.position_m[2] + below.kinematic.extents_m[2] / 2)
    return d <= r and abs(gap) <= 0.02


def stack_order(blocks: Sequence[Node]) -> list[Node]:
    """Bottom first: the widest footprint first (a wide base carries a narrow block;
    the reverse topples), ties by distance to the robot (nearest first: the stack
    stands where the arm reaches best), then left first (larger y)."""
    def key(n: Node):
        footprint = float(n.kinematic.extents_m[0] * n.kinematic.extents_m[1])
        return (-round(footprint, 5), round(float(np.hypot(*n.position_m[:2])), 3),
                -float(n.position_m[1]))
    return sorted(blocks, key=key)


CORNERS = ("top_left", "top_right", "bottom_left", "bottom_right")
SIDES = ("top_center", "middle_left", "middle_right", "bottom_center")


def corner_by(xy: np.ndarray, order: str, workspace=None) -> str:
    """The table corner nearest to (``order="nearest"``) or farthest from a point,
    as a region name; the corners' centres come from the workspace the move_to tool
    places regions in (:func:`unimanip.tools.regions.region_centre`)."""

    ws = workspace or default_workspace()
    dist = {c: float(np.linalg.norm(region_centre(c, ws) - np.asarray(xy)[:2])) for c in CORNERS}
    return (min if order == "nearest" else max)(dist, key=dist.get)


def compile_command(cmd: Command, sosg: SOSG, gripper_max_width_m: float = 0.06,
                    limits=None, workspace=None, holding: Optional[str] = None) -> Compiled:
    """The ops of ``cmd`` on ``sosg``; :class:`Refusal` when it cannot be done.
    ``limits``: the robot's (``RobotLimits``, default the A1's); ``workspace``: the table
    box regions split (default :func:`unimanip.tools.regions.default_workspace`);
    ``holding``: the node the hand holds as the command begins."""
    c = _Compiler(sosg, gripper_max_width_m, limits, workspace)
    if holding is not None and holding in c.nodes:
        # What the hand holds from before is already "named": "put the block in the
        # drawer" after "pick up the red block" is that block, and it is not grasped again.
        c.held = holding
        c.mentions.append(_Mention([c.nodes[holding]], "object"))
    absent: list[Refusal] = []
    for step in merge_pick_and_place(cmd.steps):
        try:
            c.step(step)
        except Refusal as exc:
            if absent and exc.kind == "pronoun":
                continue   # "it" had nothing to refer to because that was not found
            if exc.kind != "not_found":
                raise
            # Go on: every missing object is named at once (the agent may look again
            # for all of them), though nothing of this plan will run.
            absent.append(exc)
            c.held = None
    if absent:
        raise Refusal("; ".join(str(r) for r in absent), "not_found",
                      [m for r in absent for m in r.missing])
    if not c.ops:
        raise Refusal(f"{cmd.text!r} asks for nothing to do here")
    return Compiled(c.ops, c.notes)
