"""Map-user outputs: RZDG's zones and objects as WZDx v4.2 feeds (:mod:`rzdg.publish.wzdx`),
checked against the specification (:mod:`rzdg.publish.wzdx_spec`). numpy / pyproj only."""
from rzdg.publish.wzdx import WZDxFeeds, WZDxInputError, WZDxOptions, build_feeds, write_feeds
from rzdg.publish.wzdx_spec import (WZDX_VERSION, WZDxValidationError, check_device_feed,
                                    check_work_zone_feed)

__all__ = ['WZDX_VERSION', 'WZDxFeeds', 'WZDxInputError', 'WZDxOptions', 'WZDxValidationError',
           'build_feeds', 'check_device_feed', 'check_work_zone_feed', 'write_feeds']
