"""road/<scene>.json: written by the simulator (and by make_sim --road-only for older datasets,
the same bytes), read and checked by rzdg.format.road, each fault named."""
import json
import shutil

import pytest

from cli_lib import tool_main
from rzdg.format import RZDGFormatError, RZDGRoot, read_road


def test_every_scene_has_a_road_model_whose_zones_are_its_surveyed_objects(road_drive):
    data = RZDGRoot(road_drive)
    for scene in data.scenes():
        road = data.road(scene)
        assert road.lanes_right >= 1 and road.lane_width_m > 2.5 and len(road.centre_latlon) > 10
        ids = {g.object_id for g in data.geo_gt(scene)}
        assert road.zones and all(set(z.object_ids) <= ids for z in road.zones)
        assert all(len(z.lanes) == road.lanes_right for z in road.zones)
    assert data.road('no_such_scene') is None


def test_road_only_rewrites_the_same_files(road_drive, tmp_path):
    copy = tmp_path / 'copy'
    shutil.copytree(road_drive, copy)
    shutil.rmtree(copy / 'road')
    assert tool_main('make_sim')(['--out', str(copy), '--road-only']) == 0
    for path in sorted((road_drive / 'road').glob('*.json')):
        assert (copy / 'road' / path.name).read_bytes() == path.read_bytes()
    assert tool_main('make_sim')(['--out', str(tmp_path / 'nothing'), '--road-only']) == 2


@pytest.mark.parametrize('change, message', [
    (lambda r: r.pop('lane_width_m'), "missing key 'lane_width_m'"),
    (lambda r: r.update(centre_line_latlon=[[48.0, 11.0]]), 'at least 2 [lat, lon] points'),
    (lambda r: r['zones'][0].update(lanes=['open', 'gone']), 'zones[0].lanes: expected'),
    (lambda r: r.update(lanes_right=0), 'lanes_right must be >= 1'),
])
def test_a_malformed_road_file_is_named_with_its_field(road_drive, tmp_path, change, message):
    record = json.loads(next((road_drive / 'road').glob('*.json')).read_text())
    record['zones'] = record['zones'] or [dict(kind='x', object_ids=[], lanes=['open'])]
    change(record)
    path = tmp_path / 'sim_0000.json'
    path.write_text(json.dumps(record))
    with pytest.raises(RZDGFormatError, match=f'{path}: .*' + message.replace('[', r'\[')):
        read_road(path)
    path.write_text('{"lanes_right": 1,')
    with pytest.raises(RZDGFormatError, match='not JSON'):
        read_road(path)
