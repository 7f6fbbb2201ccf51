#!/usr/bin/env python3
"""Generates tests/questions/generated.jsonl and scenes/*.truth.json from the simulator's truth.

    tests/questions/generate.py build/lost3dsg

For every scene (levels 1-3, seeds 1-3) it runs `lost3dsg sim`, keeps the truth (the corpus test
checks that the simulator still generates it) and writes questions whose answers the truth
gives: where is / where was (by label, colour or a detail of the description when look-alikes
share a label), how many, what is on, removed objects, yes/no and history. Expected
answers name truth ids; the test maps nodes to truths through their detections.
Deterministic: the same simulator gives the same file.
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = [(level, seed) for level in (1, 2, 3) for seed in (1, 2, 3)]
PLURAL_ONLY = {"scissors", "pliers", "glasses", "sunglasses", "tongs"}


def plural(label):
    if label in PLURAL_ONLY or label.endswith("phones"):
        return label
    if label.endswith(("s", "x", "ch", "sh")):
        return label + "es"
    if label.endswith("y") and label[-2:-1] not in "aeiou":
        return label[:-1] + "ies"
    return label + "s"


def detail(description):
    """The first detail of a canonical description: "... mug with a chipped rim and ..."."""
    if " with " not in description:
        return None
    return description.split(" with ", 1)[1].split(" and ")[0]


def timelines(truth):
    """Per object: [(seq, box or None)], box None from a removal on."""
    out = {}
    for event in truth["events"]:
        box = (event["min"], event["max"]) if event["kind"] != "remove" else None
        out.setdefault(event["id"], []).append((event["seq"], box))
    return out


def box_at(timeline, seq):
    box = None
    for at, b in timeline:
        if at <= seq:
            box = b
    return box


def surface_of(box, supports):
    (lo, hi) = box
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    for sid, (slo, shi) in supports.items():
        if slo[0] <= cx <= shi[0] and slo[1] <= cy <= shi[1] and abs(lo[2] - shi[2]) < 0.1:
            return sid
    return None


class Scene:
    def __init__(self, name, truth, last_seq):
        self.name = name
        self.objects = {o["id"]: o for o in truth["objects"]}
        self.lines = timelines(truth)
        self.last = last_seq
        self.supports = {i: box_at(self.lines[i], 0) for i, o in self.objects.items()
                         if o["layer"] == "support"}
        self.removed = {e["id"]: e["seq"] for e in truth["events"] if e["kind"] == "remove"}
        self.first_seen = {}
        for e in truth["events"]:
            if e["kind"] == "place" and e["id"] not in self.first_seen:
                self.first_seen[e["id"]] = e.get("in_view_seqs", [])
        self.out = []

    def things(self, seq):
        return [i for i, o in self.objects.items()
                if o["layer"] == "object" and box_at(self.lines[i], seq) is not None]

    def ask(self, form, text, expect):
        self.out.append({"scene": self.name, "form": form, "q": text, "expect": expect})

    def phrase(self, oid, among):
        """The shortest phrase that names `oid` alone among `among`: label, colour, detail."""
        o = self.objects[oid]
        same = [i for i in among if self.objects[i]["label"] == o["label"] and i != oid]
        if not same:
            return "the " + o["label"]
        if all(self.objects[i]["color"] != o["color"] for i in same):
            return "the %s %s" % (o["color"], o["label"])
        d = detail(o["description"])
        if d and all(d not in self.objects[i]["description"] for i in same):
            return "the %s with %s" % (o["label"], d)
        return None

    def generate(self):
        live = self.things(self.last)
        for oid in sorted(live):
            p = self.phrase(oid, live)
            if p:
                form = "where is" if " with " not in p else "where is (detail)"
                self.ask(form, "where is " + p, {"top": oid})
                # History covers removed nodes too: name it among every object there was.
                everyone = [i for i in self.objects if self.objects[i]["layer"] == "object"]
                h = self.phrase(oid, everyone)
                if h:
                    self.ask("history", "history of " + h, {"top": oid})
        for oid, line in sorted(self.lines.items()):
            if self.objects[oid]["layer"] != "object":
                continue
            # Mid-way through the frames that saw it placed: where it was then.
            seen = self.first_seen.get(oid, [])
            if not seen:
                continue
            seq = seen[len(seen) // 2]
            p = self.phrase(oid, self.things(seq))
            if p and box_at(line, seq) is not None:
                self.ask("where was", "where was %s at seq %d" % (p, seq), {"top": oid})
        labels = sorted({self.objects[i]["label"] for i in self.objects
                         if self.objects[i]["layer"] == "object"})
        for label in labels:
            n = sum(1 for i in live if self.objects[i]["label"] == label)
            self.ask("how many", "how many %s are there" % plural(label), {"count": n})
        for sid in sorted(self.supports):
            on = [i for i in live if surface_of(box_at(self.lines[i], self.last),
                                                self.supports) == sid]
            self.ask("what is on", "what is on the " + self.objects[sid]["label"],
                     {"set": sorted(on)})
        # Is there one (yes); is it on its own surface (yes) and on the next one (no)?
        order = sorted(self.supports)
        for oid in sorted(live):
            p = self.phrase(oid, live)
            if not p:
                continue
            self.ask("yes/no", "is there " + p.replace("the ", "a ", 1), {"yes": True})
            own = surface_of(box_at(self.lines[oid], self.last), self.supports)
            if own is None or len(order) < 2:
                continue
            other = order[(order.index(own) + 1) % len(order)]
            if self.objects[other]["label"] == self.objects[own]["label"]:
                continue
            for sid in (own, other):
                self.ask("yes/no", "is %s on the %s" % (p, self.objects[sid]["label"]),
                         {"yes": sid == own})
        for oid in sorted(self.removed):
            label = self.objects[oid]["label"]
            if any(self.objects[i]["label"] == label for i in live):
                continue
            self.ask("removed", "where is the " + label, {"top": oid, "state": "removed"})
            self.ask("yes/no", "is there a " + label, {"yes": False})


def main():
    binary = sys.argv[1]
    os.makedirs(os.path.join(HERE, "scenes"), exist_ok=True)
    questions = []
    for level, seed in SCENES:
        name = "level%d-seed%d" % (level, seed)
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([binary, "sim", "--level", str(level), "--seed", str(seed),
                            "--out", tmp], check=True, stdout=subprocess.DEVNULL)
            with open(os.path.join(tmp, "truth.json")) as f:
                text = f.read()
            with open(os.path.join(tmp, "frames.jsonl")) as f:
                last = max(json.loads(l).get("seq", 0) for l in f if l.strip())
        with open(os.path.join(HERE, "scenes", name + ".truth.json"), "w") as f:
            f.write(text)
        scene = Scene(name, json.loads(text), last)
        scene.generate()
        questions += scene.out
    with open(os.path.join(HERE, "generated.jsonl"), "w") as f:
        for q in questions:
            f.write(json.dumps(q, sort_keys=True) + "\n")
    print("%d questions" % len(questions))


if __name__ == "__main__":
    main()
