"""Templates and instances: each template's task is realizable on its known
map, its events file reads against it, every find comes from a site the
robot keeps visiting, and the same seed gives the same files."""
import json

import pytest
from hypothesis import given, settings

from gr1kit.bench import TARGET, TEMPLATES, make_instance, resynthesis_sentences, template
from gr1kit.errors import InputError
from gr1kit.run import read_events
from gr1kit.tasks import task_from_document
from gr1kit.testing import assert_expansion, assert_realizable, template_tasks


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_each_template_is_realizable_on_its_known_map_and_its_events_read(name, tmp_path):
    @settings(max_examples=8)
    @given(template_tasks(templates=[name], max_regions=12))
    def check(inst):
        loaded = task_from_document(inst.task)
        assert_realizable(loaded)
        path = tmp_path / "events.json"
        path.write_text(json.dumps(inst.events))
        script = read_events(str(path), loaded.compiled)
        assert len(script.events) == len(inst.expansion.reveals)
        assert_expansion(inst.plan.map, inst.expansion, inst.plan.min_width)
        roles = dict(inst.roles)
        t = inst.template
        assert all(roles[r.site] in t.patrolled for r in inst.expansion.reveals)
        groups = dict(inst.groups)
        for g in t.required:
            assert g == TARGET or groups[g], (g, groups)
        if t.required:
            assert roles[inst.expansion.start] == t.required[0]
        triggers = {tr.sensor: tr.group for tr in loaded.compiled.resynthesis_triggers}
        for e in inst.events["events"]:
            assert triggers[e["discover"]["sensor"]] == roles[e["discover"]["region"]]
    check()


def test_the_same_seed_gives_the_same_files():
    a = make_instance(12, 3, "deliver", 7)
    b = make_instance(12, 3, "deliver", 7)
    assert (a.task, a.events) == (b.task, b.events)
    assert make_instance(12, 3, "deliver", 8).task != a.task
    assert make_instance(12, 3, "deliver", 7, order="bfs").task["options"]["exploration"] == "bfs"


def test_bad_choices_are_refused_listing_the_valid_ones():
    with pytest.raises(InputError, match="choose one of search_rescue, classroom"):
        template("nope")
    with pytest.raises(InputError, match="dfs or bfs"):
        make_instance(5, 2, "patrol", 0, order="sideways")
    with pytest.raises(InputError, match="needs rooms for Pickups, Dropoffs"):
        make_instance(8, 2, "deliver", 0)


def test_resynthesis_sentences_name_each_trigger_once():
    lines = resynthesis_sentences((("A", "newA"), ("B", "newB")))
    assert lines == [
        "If you are sensing newA then do re-synthesize and add to A",
        "If you are sensing newB then do re-synthesize and add to B",
        "If you are sensing newA or you are sensing newB then stay there",
        "If you are not sensing newA and you are not sensing newB then do not re-synthesize",
        "Always not (newA and newB)",
        "Infinitely often not newA and not newB"]
