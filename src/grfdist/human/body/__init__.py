"""Body and foot models from markers: the foot's sole and landmarks, gait events, walking direction and treadmill belt, the body-segment model of the demand, the markers' clock."""
