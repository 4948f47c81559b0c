#!/usr/bin/env python3
"""Derives the embedded reasoner's commonsense tables from human-annotated sources.

Usage: scripts/build-knowledge.py [SHARED_DIR] [--no-wordnet]   (default: ../shared beside the checkout)

WordNet 3.0 (Debian's wordnet-base) is required: without it the lexicon shrinks from ~33,000 to
~500 rows and the committed tables change. `--no-wordnet` builds the small tables on purpose.
Writes crates/godhs-reason/knowledge/*.tsv (text, diffable). Sources, all MIT:
  - Housekeep annotations: where 10 people put each of 269 objects, by room and receptacle
    (housekeep_object_room_receptacle_votes.json: n_correct votes per room|receptacle);
  - BEHAVIOR-1K BDDL: initial-state relations of 1,016 human-written activities (ontop, inside,
    inroom, with the room), room inventories of 51 scenes (also used as object -> room
    evidence), and synset hypernyms;
  - TidyBot: 96 human-written tidy-up scenarios (object -> receptacle placements, with the room).
ProcTHOR and iTHOR data are never read here: they are what the reasoner is scored on.

Tables (object_room and object_receptacle hold mixed probabilities; the others, counts):
  object_room.tsv       object  room        weight  sources
  object_receptacle.tsv object  receptacle  weight  sources
  receptacle_feature.tsv receptacle feature weight  sources
  room_receptacle.tsv   room    receptacle  p       sources (P(receptacle | room), any object)
  room_inventory.tsv    room    object      count
  lexicon.tsv           term    concept     via     (synonyms and WordNet hypernyms, BDDL synsets)
  category.tsv          term    synset      members name (WordNet categories above annotated objects)
"""
import csv
import json
import os
import re
import sys
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ARGS = [a for a in sys.argv[1:] if a != "--no-wordnet"]
NO_WORDNET = "--no-wordnet" in sys.argv[1:]
SHARED = ARGS[0] if ARGS else os.path.join(ROOT, "..", "shared")
DATA = os.path.join(SHARED, "data")
OUT = os.path.join(ROOT, "crates", "godhs-reason", "knowledge")

# Receptacles whose contents are inside them (doors, drawers, basins, bins); the rest hold things on top.
INSIDE_RECEPTACLES = {
    "bottom cabinet", "top cabinet", "cabinet", "fridge", "refrigerator", "dishwasher", "washer",
    "dryer", "oven", "microwave", "basket", "shelf", "bookshelf", "drawer", "wardrobe",
    "closet", "sink", "bathtub", "box", "bin", "trash can", "hamper", "bag", "pot", "bowl",
    "container", "storage box", "jar", "bucket",
}

# Receptacles with both a top people put things on and an interior (a chest of drawers):
# Housekeep's votes name the receptacle, not which of the two, so they set no feature of it.
DUAL_RECEPTACLES = {"chest"}


def check(path):
    if not os.path.exists(path):
        sys.exit(f"build-knowledge: {path} is missing; pass the shared/ folder as the first argument")
    return path


def words(name):
    """A source name as plain lowercase words: 'coffee_table' -> 'coffee table'."""
    name = name.split(".n.")[0] if ".n." in name else name
    name = re.sub(r"-[a-z0-9]{6}$", "", name)  # BDDL scene object suffixes like '-lpwbgm'
    name = name.replace("__", " ").replace("_", " ").replace("-", " ")
    return re.sub(r"\s+", " ", name).strip().lower()


ROOM_NAMES = {"childs room": "childs room", "home office": "study", "private office": "study",
              "shared office": "study", "television room": "living room", "lobby": "corridor",
              "entryway": "corridor"}


def room_name(r):
    w = words(r)
    w = re.sub(r" \d+$", "", w)
    return ROOM_NAMES.get(w, w)


# Per source, so that each source's counts become a distribution per object before they are mixed.
room_src = {"housekeep": defaultdict(float), "bddl": defaultdict(float), "tidybot": defaultdict(float), "scenes": defaultdict(float)}
recep_src = {"housekeep": defaultdict(float), "bddl": defaultdict(float), "tidybot": defaultdict(float)}
# How much each receptacle of a room holds, whatever the object: (room, receptacle) -> weight.
room_recep_src = {"housekeep": defaultdict(float), "bddl": defaultdict(float), "tidybot": defaultdict(float)}
# How much each source counts when mixed: Housekeep and TidyBot say where things belong; BDDL
# relations come from chores (many set in kitchens) and count half.
SOURCE_WEIGHT = {"housekeep": 1.0, "tidybot": 1.0, "bddl": 0.5, "scenes": 1.0}
recep_feature = defaultdict(float)
inventory = defaultdict(float)
sources = defaultdict(set)

# Housekeep: votes of 10 annotators per object, room and receptacle.
votes = json.load(open(check(os.path.join(DATA, "housekeep/annotations/housekeep_object_room_receptacle_votes.json"))))
# Annotators judged each room on its own (correct / misplaced / implausible for every receptacle
# listed there), so a room's weight for an object is how at home the object is across the room:
# the mean share of "correct" votes over the receptacles the room lists, squared to sharpen the
# contrast between rooms (the best single receptacle, used before, said that apples belong in the
# living room as much as in the kitchen). A receptacle's weight sums over rooms.
for obj, entries in votes.items():
    o = words(obj)
    correct, listed = defaultdict(float), defaultdict(int)
    for e in entries:
        room, recep = e["room_receptacle"].split("|")
        r, c = room_name(room), words(recep)
        listed[r] += 1
        n = e["n_correct"] / 10.0
        if n <= 0:
            continue
        rank = max(e.get("mean_rank_correct") or 1.0, 1.0)
        correct[r] += n
        recep_src["housekeep"][(o, c)] += n / rank
        room_recep_src["housekeep"][(r, c)] += n
        sources[("room_recep", r, c)].add("housekeep")
        sources[("room", o, r)].add("housekeep")
        sources[("recep", o, c)].add("housekeep")
        if c not in DUAL_RECEPTACLES:
            f = "inside" if c in INSIDE_RECEPTACLES else "top"
            recep_feature[(c, f)] += n
            sources[("feat", c, f)].add("housekeep")
    for r, w in correct.items():
        room_src["housekeep"][(o, r)] += (w / listed[r]) ** 2
for line in open(check(os.path.join(DATA, "housekeep/annotations/room_recep.txt"))):
    if "|" in line:
        room, recep = line.strip().split("|")
        inventory[(room_name(room), words(recep))] += 1

# BDDL: initial-state relations with their rooms.
PRED_FEATURE = {"ontop": "top", "inside": "inside", "under": "bottom"}
IGNORE_TARGETS = {"floor", "agent", "wall", "ceiling", "ground"}
with open(check(os.path.join(DATA, "bddl/bddl_init_relations.csv"))) as f:
    for row in csv.DictReader(f):
        p = row["predicate"]
        o = words(row["obj_synset"])
        if o in IGNORE_TARGETS:  # the robot itself ("agent"), the floor: not things to find
            continue
        room = room_name(row["target_room"]) if row["target_room"] else ""
        if p == "inroom" and room:
            room_src["bddl"][(o, room)] += 1
            inventory[(room, o)] += 1
            sources[("room", o, room)].add("bddl")
        elif p in PRED_FEATURE:
            t = words(row["target_synset"])
            if room:
                room_src["bddl"][(o, room)] += 1
                sources[("room", o, room)].add("bddl")
            if t in IGNORE_TARGETS:
                continue
            recep_src["bddl"][(o, t)] += 1
            if room:
                room_recep_src["bddl"][(room, t)] += 1
                sources[("room_recep", room, t)].add("bddl")
            recep_feature[(t, PRED_FEATURE[p])] += 1
            sources[("recep", o, t)].add("bddl")
            sources[("feat", t, PRED_FEATURE[p])].add("bddl")

# BDDL room inventories of 51 scenes.
scenes = json.load(open(check(os.path.join(DATA, "bddl/combined_room_object_list.json"))))["scenes"]
for scene in scenes.values():
    for room, objs in scene.items():
        r = room_name(room)
        for name, count in objs.items():
            inventory[(r, words(name))] += float(count)
            room_src["scenes"][(words(name), r)] += float(count)
            sources[("room", words(name), r)].add("bddl-scenes")

# TidyBot: human tidy-up placements (a tiny YAML subset, read by hand: stdlib only).
def tidybot(path):
    scenarios, cur, key = [], None, None
    for raw in open(path):
        line = raw.rstrip("\n")
        if line.startswith("- annotator_notes:"):
            cur = {"room": "", "placements": []}
            scenarios.append(cur)
            key = None
            continue
        if cur is None:
            continue
        m = re.match(r"^  (\w+):\s*(.*)$", line)
        if m:
            key = m.group(1)
            if key == "room":
                cur["room"] = m.group(2).strip()
            continue
        if key in ("seen_placements", "unseen_placements"):
            m1 = re.match(r"^  - - (.*)$", line)
            m2 = re.match(r"^    - (.*)$", line)
            if m1:
                cur["placements"].append([m1.group(1).strip()])
            elif m2 and cur["placements"] and len(cur["placements"][-1]) == 1:
                cur["placements"][-1].append(m2.group(1).strip())
    return scenarios

for sc in tidybot(check(os.path.join(DATA, "tidybot/scenarios.yml"))):
    r = room_name(sc["room"]) if sc["room"] else ""
    for pl in sc["placements"]:
        if len(pl) != 2:
            continue
        o, c = words(pl[0]), words(pl[1])
        recep_src["tidybot"][(o, c)] += 1
        sources[("recep", o, c)].add("tidybot")
        if r:
            room_src["tidybot"][(o, r)] += 1
            sources[("room", o, r)].add("tidybot")
            inventory[(r, c)] += 1
            room_recep_src["tidybot"][(r, c)] += 1
            sources[("room_recep", r, c)].add("tidybot")

# Receptacle names of BDDL and TidyBot mapped onto Housekeep's, so that one receptacle is one row.
RECEP_CANON = {
    "countertop": "counter", "kitchen counter": "counter", "electric refrigerator": "fridge",
    "refrigerator": "fridge", "top shelf": "shelf", "bottom shelf": "shelf", "shelving unit": "shelf",
    "bookcase": "shelf", "bookshelf": "shelf", "dining table": "table", "kitchen table": "table",
    "side table": "table", "nightstand": "bottom cabinet", "night stand": "bottom cabinet",
    "dresser": "chest", "chest of drawers": "chest", "cabinet": "bottom cabinet", "ashcan": "trash can",
    "garbage can": "trash can", "trash bin": "trash can", "wardrobe": "closet",
}


def canon_recep(table):
    out = defaultdict(float)
    for (o, c), w in table.items():
        out[(o, RECEP_CANON.get(c, c))] += w
    return out


def mix_fast(per_source, weights=None):
    by_obj = defaultdict(list)
    for src, table in per_source.items():
        for (o, k), w in table.items():
            by_obj[o].append((src, k, w))
    out = defaultdict(float)
    for o, entries in by_obj.items():
        tot = defaultdict(float)
        for src, _, w in entries:
            tot[src] += w
        weights = weights or SOURCE_WEIGHT
        norm = sum(weights[s] for s in tot if tot[s] > 0)
        for src, k, w in entries:
            out[(o, k)] += weights[src] * w / tot[src] / norm
    return out

# For rooms, the objects as they lie in the 51 BDDL scenes (human-designed layouts) count most;
# BDDL's chores (cleaning a toothbrush in the kitchen) say little about where things are kept: a
# fifth; TidyBot names the room a tidy-up scenario is set in (mostly living rooms), not where each
# thing is kept in a house: a tenth. These weights, the squared Housekeep share and SHRINK were
# chosen on the 100 ProcTHOR train houses (`godhs reasoner eval`), never on the val houses.
ROOM_WEIGHT = {"housekeep": 1.0, "tidybot": 0.1, "bddl": 0.2, "scenes": 3.0}
object_room = mix_fast(room_src, ROOM_WEIGHT)
object_recep = mix_fast({k: canon_recep(v) for k, v in recep_src.items()})
recep_feature = canon_recep(recep_feature)
# P(receptacle | room): the share of a room's placements each receptacle takes, whatever the
# object (Housekeep's "correct" votes, BDDL relations with their room, TidyBot placements with
# theirs), each source a distribution per room, mixed with SOURCE_WEIGHT. A toilet holds 6% of
# what people put in a bathroom; a bucket, nothing.
room_recep = mix_fast({k: canon_recep(v) for k, v in room_recep_src.items()})

# Lexicon: BDDL synsets and their hypernyms, and BDDL category names, so that any term can back off
# to a concept with knowledge. Hand-written synonyms (our own list) cover common household words.
known = {o for (o, _) in object_room} | {o for (o, _) in object_recep} | {c for (_, c) in object_recep}
hyper = {}
with open(check(os.path.join(DATA, "bddl/synsets.csv"))) as f:
    for row in csv.DictReader(f):
        hs = [h.strip() for h in row["hypernyms"].split(",") if h.strip()]
        hyper[row["synset"]] = hs
categories = {}
with open(check(os.path.join(DATA, "bddl/category_mapping.csv"))) as f:
    for row in csv.DictReader(f):
        categories[words(row["category"])] = row["synset"]

def ancestor_with_knowledge(synset, depth=0, seen=None):
    seen = seen or set()
    if synset in seen or depth > 12:
        return None
    seen.add(synset)
    w = words(synset)
    if w in known and depth > 0:
        return w
    for h in hyper.get(synset, []):
        a = ancestor_with_knowledge(h, depth + 1, seen)
        if a:
            return a
    return None

lexicon = {}
for s in hyper:
    w = words(s)
    if w in known:
        continue
    a = ancestor_with_knowledge(s)
    if a:
        lexicon[w] = (a, "wordnet:" + s)
for cat, s in categories.items():
    if cat in known or cat in lexicon:
        continue
    w = words(s)
    if w in known:
        lexicon[cat] = (w, "bddl-category:" + s)
    else:
        a = ancestor_with_knowledge(s)
        if a:
            lexicon[cat] = (a, "bddl-category:" + s)

# WordNet 3.0 (Debian's wordnet-base, /usr/share/wordnet; licence in knowledge/LICENSE-WordNet.txt):
# every noun lemma whose hypernyms reach, within 10 steps, a synset with a lemma we have knowledge
# of, maps to that concept. Missing WordNet only shrinks the lexicon (a message says so).
WORDNET = os.environ.get("WORDNET_DIR", "/usr/share/wordnet")
data_noun = os.path.join(WORDNET, "data.noun")
if os.path.exists(data_noun) and not NO_WORDNET:
    syn_words, syn_hyper = {}, {}
    for line in open(data_noun, encoding="latin-1"):
        if line.startswith("  "):
            continue
        parts = line.split(" | ")[0].split()
        off, n = parts[0], int(parts[3], 16)
        lemmas = [parts[4 + 2 * i].lower().replace("_", " ") for i in range(n)]
        lemmas = [re.sub(r"\(.*\)$", "", l) for l in lemmas]
        k = 4 + 2 * n
        npt = int(parts[k])
        hypers = []
        for j in range(npt):
            sym, target, pos = parts[k + 1 + 4 * j], parts[k + 2 + 4 * j], parts[k + 3 + 4 * j]
            if sym in ("@", "@i") and pos == "n":
                hypers.append(target)
        syn_words[off], syn_hyper[off] = lemmas, hypers
    def ancestors(off, steps):
        """The hypernyms of `off` up to `steps` levels, breadth first, each once."""
        frontier, seen = [off], {off}
        for _ in range(steps):
            nxt = []
            for o in frontier:
                for h in syn_hyper.get(o, []):
                    if h not in seen:
                        seen.add(h)
                        nxt.append(h)
                        yield h
            frontier = nxt
    senses = {}  # lemma -> its synsets, most frequent first
    index_noun = os.path.join(WORDNET, "index.noun")
    for line in open(index_noun, encoding="latin-1"):
        if line.startswith(" "):
            continue
        parts = line.split()
        # lemma pos synset_cnt p_cnt [ptr_symbol...] sense_cnt tagsense_cnt offset (most frequent first)...
        senses[parts[0].replace("_", " ")] = parts[4 + int(parts[3]) + 2:]
    first_sense = {w: ss[0] for w, ss in senses.items() if ss}
    SENSE_RANK = 4
    def names(w, off):
        """Whether the known lemma `w` can stand for synset `off`: one of its SENSE_RANK most
        frequent senses. A dining table is also a "board" (its sixth sense), but the known board
        is a plank; a chest of drawers is a "chest" (its fourth)."""
        return w in known and off in senses.get(w, [off])[:SENSE_RANK]
    def wn_concept(off):
        return next(((w, h) for h in ancestors(off, 10) for w in syn_words.get(h, []) if names(w, h)),
                    None)
    added = 0
    for off, lemmas in syn_words.items():
        todo = [w for w in lemmas if w not in known and w not in lexicon]
        if not todo:
            continue
        hit = next(((w, off) for w in lemmas if names(w, off)), None) or wn_concept(off)
        if hit:
            for w in todo:
                lexicon[w] = (hit[0], "wordnet3:" + hit[1])
                added += 1
    print(f"WordNet: {added} lemmas mapped")

    # Pooled concepts: a lemma with no annotated ancestor (binoculars, fossil, eclair) is treated
    # like its annotated relatives. Walking up at most POOL_STEPS hypernyms, the first synset that
    # is not one of the most general (POOL_STOP) and has at least POOL_MIN annotated objects among
    # its descendants (within POOL_STEPS below it) and lies below an artifact, a food or a plant part
    # becomes a concept of its own, named by its first
    # lemma; its rows are the mean of its members' distributions, marked 'wordnet-pool' in the
    # sources column (the room prior leaves them out). No lemma resolved above changes.
    POOL_STEPS, POOL_MIN = 6, 3
    POOL_STOP = {"entity", "physical entity", "abstraction", "abstract entity", "object",
                 "physical object", "whole", "unit", "artifact", "artefact", "instrumentality",
                 "instrumentation", "matter", "substance", "thing", "living thing", "animate thing",
                 "organism", "being", "causal agent", "cause", "part", "portion", "piece",
                 "relation", "group", "grouping", "attribute", "measure", "psychological feature",
                 "communication", "creation", "commodity", "goods", "material", "stuff",
                 "natural object", "solid", "structure", "construction", "device", "container",
                 "covering", "implement", "equipment", "article"}
    room_of, recep_of = defaultdict(dict), defaultdict(dict)
    for (o, r), w in object_room.items():
        room_of[o][r] = w
    for (o, c), w in object_recep.items():
        recep_of[o][c] = w
    members = defaultdict(set)
    for off, lemmas in syn_words.items():
        objs = [w for w in lemmas if w in room_of and w in recep_of]
        if not objs:
            continue
        frontier, seen = [off], {off}
        for _ in range(POOL_STEPS + 1):
            for o in frontier:
                members[o].update(objs)
            frontier = [h for o in frontier for h in syn_hyper.get(o, []) if h not in seen]
            seen.update(frontier)
    # Only household things pool: synsets below an artifact, a food or a plant part.
    POOL_ROOTS = {"artifact", "food", "plant part"}
    under_root = {}
    def household(off, depth=0):
        if off not in under_root:
            under_root[off] = False
            if any(w in POOL_ROOTS for w in syn_words[off]):
                under_root[off] = True
            elif depth < 20:
                under_root[off] = any(household(h, depth + 1) for h in syn_hyper.get(off, []))
        return under_root[off]
    pooled = {}
    def pool_for(off, exclude=frozenset()):
        """The nearest ancestor that pools, and its annotated members (less `exclude`)."""
        for h in ancestors(off, POOL_STEPS):
            others = members[h] - exclude
            if (not any(w in POOL_STOP for w in syn_words[h])
                    and len(others) >= POOL_MIN and household(h)):
                return h, others
        return None
    # Shrinkage: an object known from a few relations (toothpaste: one chore, set in a bedroom)
    # is pulled towards its kind. P(room | o) = (n P_o + SHRINK P_kind) / (n + SHRINK), with n the
    # evidence behind P_o (10 for Housekeep's ten annotators, one per BDDL relation, TidyBot
    # placement and scene room, the scenes capped at 10) and P_kind the mean of the annotated
    # objects below o's nearest pooling ancestor (its most frequent noun sense, from index.noun).
    SHRINK = 3.0
    evidence = defaultdict(float)
    for src in ("bddl", "tidybot", "scenes"):
        for (o, _), w in room_src[src].items():
            evidence[(src, o)] += w
    hk_objects = {o for (o, _) in room_src["housekeep"]}
    def n_evidence(o):
        return ((10.0 if o in hk_objects else 0.0) + evidence[("bddl", o)]
                + evidence[("tidybot", o)] + min(evidence[("scenes", o)], 10.0))
    shrunk = 0
    for o in sorted(room_of):
        off = first_sense.get(o)
        if off is None:
            continue
        hit = pool_for(off, {o})
        if not hit:
            continue
        _, kin = hit
        kind = defaultdict(float)
        for m in kin:
            tot = sum(room_of[m].values())
            for r, w in room_of[m].items():
                kind[r] += w / tot / len(kin)
        n = n_evidence(o)
        tot = sum(room_of[o].values())
        new = {r: (n * room_of[o].get(r, 0.0) / tot + SHRINK * kind.get(r, 0.0)) / (n + SHRINK)
               for r in set(room_of[o]) | set(kind)}
        for r, w in new.items():
            object_room[(o, r)] = w
            if kind.get(r, 0.0) > 0:
                sources[("room", o, r)].add("wordnet-kind")
        shrunk += 1
    print(f"WordNet: {shrunk} objects shrunk towards their kind (SHRINK {SHRINK})")
    pooled_lemmas = 0
    for first_only in (True, False):
        for off, lemmas in sorted(syn_words.items()):
            todo = [w for w in lemmas if w not in known and w not in lexicon]
            # A lemma pools through its most frequent sense (index.noun) where that one pools:
            # "brush" the implement, not the contact of an electric motor; else through any.
            todo = [w for w in todo if not first_only or first_sense.get(w, off) == off]
            if not todo:
                continue
            hit = pool_for(off)
            if not hit:
                continue
            h, mem = hit
            name = syn_words[h][0]
            if name not in pooled:
                pooled[name] = h
                for table, per in ((object_room, room_of), (object_recep, recep_of)):
                    mean = defaultdict(float)
                    for m in sorted(mem):
                        tot = sum(per[m].values())
                        for k, w in per[m].items():
                            mean[k] += w / tot / len(mem)
                    kind = "room" if table is object_room else "recep"
                    for k, w in mean.items():
                        table[(name, k)] += w
                        sources[(kind, name, k)].add("wordnet-pool")
            for w in todo:
                if w != name:
                    lexicon[w] = (name, "wordnet3-pool:" + h)
                    pooled_lemmas += 1
    print(f"WordNet: {len(pooled)} pooled concepts for {pooled_lemmas} more lemmas")

    # Categories (requests in words: "some fruit", "tableware"): every household synset (below
    # an artifact, a food or a plant part, not one of the most general, CAT_STOP) that lies within
    # CAT_STEPS hypernyms above at least CAT_MIN annotated objects is a category whose members are
    # those objects. An object counts through its most frequent sense among the SENSE_RANK most
    # frequent that is a household one (a computer mouse, not the animal; a pen for writing, not
    # a pig's), or its first sense. A lemma names the
    # category of its most frequent such sense among its SENSE_RANK most frequent; an annotated
    # object that is itself a category ("cup": teacup, mug) lists itself first.
    CAT_STEPS, CAT_MIN = 8, 2
    CAT_STOP = {"entity", "physical entity", "abstraction", "abstract entity", "object",
                "physical object", "whole", "unit", "artifact", "artefact", "instrumentality",
                "instrumentation", "matter", "substance", "thing", "part", "portion", "piece",
                "relation", "group", "grouping", "attribute", "measure", "psychological feature",
                "communication", "creation", "commodity", "goods", "material", "stuff",
                "natural object", "solid", "structure", "construction", "article",
                "plant part", "plant structure"}
    cat_members = defaultdict(set)
    for o in room_of:
        if o not in recep_of:
            continue
        offs = [s for s in senses.get(o, [])[:SENSE_RANK] if household(s)][:1]
        offs = offs or senses.get(o, [])[:1]
        for off in offs:
            cat_members[off].add(o)
            for h in ancestors(off, CAT_STEPS):
                cat_members[h].add(o)
    categories = {}
    for w, ss in sorted(senses.items()):
        for off in ss[:SENSE_RANK]:
            mem = cat_members.get(off, set())
            if (len(mem) >= CAT_MIN and household(off)
                    and not any(l in CAT_STOP for l in syn_words.get(off, []))):
                first = [w] if w in mem else []
                categories[w] = (off, first + sorted(mem - {w}))
                break
    cat_lemmas = {off: syn_words.get(off, []) for off, _ in categories.values()}
    print(f"WordNet: {len(categories)} category terms")
elif NO_WORDNET:
    print(f"WordNet not used (--no-wordnet): the lexicon holds synonyms and BDDL synsets only")
else:
    sys.exit(f"build-knowledge: WordNet not found at {data_noun}; install Debian's wordnet-base "
             "(apt-get install wordnet-base) or set WORDNET_DIR; --no-wordnet builds the small "
             "lexicon on purpose (it changes the committed tables)")

os.makedirs(OUT, exist_ok=True)
categories = globals().get("categories", {})
cat_lemmas = globals().get("cat_lemmas", {})

def write(name, header, rows):
    with open(os.path.join(OUT, name), "w") as f:
        f.write("# " + "\t".join(header) + "\n")
        for r in rows:
            f.write("\t".join(str(x) for x in r) + "\n")

def fmt(x):
    return f"{x:.4f}".rstrip("0").rstrip(".")

write("object_room.tsv", ["object", "room", "p", "sources"],
      sorted((o, r, fmt(w), "+".join(sorted(sources[("room", o, r)]))) for (o, r), w in object_room.items() if w > 0))
write("object_receptacle.tsv", ["object", "receptacle", "p", "sources"],
      sorted((o, c, fmt(w), "+".join(sorted(sources[("recep", o, c)]))) for (o, c), w in object_recep.items() if w > 0))
write("receptacle_feature.tsv", ["receptacle", "feature", "weight", "sources"],
      sorted((c, f, fmt(w), "+".join(sorted(sources[("feat", c, f)]))) for (c, f), w in recep_feature.items() if w > 0))
write("room_receptacle.tsv", ["room", "receptacle", "p", "sources"],
      sorted((r, c, fmt(w), "+".join(sorted(sources[("room_recep", r, c)]))) for (r, c), w in room_recep.items() if w > 0 and r and c))
write("room_inventory.tsv", ["room", "object", "count"],
      sorted((r, o, fmt(w)) for (r, o), w in inventory.items() if w > 0 and r and o))
write("lexicon.tsv", ["term", "concept", "via"], sorted((t, c, v) for t, (c, v) in lexicon.items()))
if categories:
    # A category's name: the first of its synset's lemmas (WordNet's order) that names it, so that
    # "vegetable, veggie, veg" is the vegetable, not the veg.
    def cat_name(off):
        return next((w for w in cat_lemmas.get(off, []) if categories.get(w, (None,))[0] == off), "")
    write("category.tsv", ["term", "synset", "members", "name"],
          [(t, "wordnet3:" + off, ",".join(m), cat_name(off)) for t, (off, m) in sorted(categories.items())])
for name in ["object_room.tsv", "object_receptacle.tsv", "receptacle_feature.tsv", "room_receptacle.tsv", "room_inventory.tsv", "lexicon.tsv"] + (["category.tsv"] if categories else []):
    n = sum(1 for _ in open(os.path.join(OUT, name))) - 1
    print(f"{name}: {n} rows")
