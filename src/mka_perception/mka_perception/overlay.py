"""Debug overlay of a :class:`~mka_perception.pipeline.Prediction` on the colour image."""
from __future__ import annotations

import cv2
import numpy as np

# RGB colour per role, in contract order (functional finger, little finger, wrist).
ROLE_COLOURS = ((255, 60, 60), (60, 200, 255), (255, 220, 40))


def draw_prediction(rgb: np.ndarray, prediction) -> np.ndarray:
    """RGB copy with the object mask tinted, candidates as small grey dots and each
    keypoint as a role-coloured circle labelled with its role initial and score."""
    image = rgb.copy()
    mask = prediction.masks.object_mask
    image[mask] = (0.6 * image[mask] + 0.4 * np.array([0, 255, 0])).astype(np.uint8)
    for (u, v), ok in zip(prediction.candidates.pixels, prediction.candidates.valid):
        if ok:
            cv2.circle(image, (int(u), int(v)), 2, (200, 200, 200), -1)
    for (u, v), role, score, colour, valid in zip(prediction.pixels, prediction.roles,
                                                  prediction.scores, ROLE_COLOURS,
                                                  prediction.valid):
        centre = (int(round(u)), int(round(v)))
        cv2.circle(image, centre, 6, colour, 2 if valid else 1)
        cv2.putText(image, f"{role[0].upper()} {score:.2f}", (centre[0] + 7, centre[1] - 7),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
    return image
