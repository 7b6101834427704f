"""Camera input: ArUco detection, camera model files, ChArUco calibration and recording of demonstrations.

This package is an adapter at the edge (STYLE.md principle 2): it imports OpenCV, the core never does. Importing the
package itself imports nothing heavy; the modules that need OpenCV import it themselves.
"""
