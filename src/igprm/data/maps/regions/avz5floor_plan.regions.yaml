# Named places of the AVZ fifth-floor plan drawing (avz5floor_plan, 0.045 m/px, origin [0, 0, 0]).
# Illustrative names: drawn by eye on the plan image; the real room uses are not known.
# Polygons in metres in the map frame (x right, y up from the image's lower-left corner).
regions:
  - name: north corridor
    aliases: [upper corridor]
    polygon: [[7.1, 15.2], [9.5, 15.2], [9.5, 27.9], [7.1, 27.9]]
  - name: south corridor
    aliases: [lower corridor]
    polygon: [[7.1, 6.0], [10.9, 6.0], [10.9, 15.0], [7.1, 15.0]]
  - name: entrance
    aliases: [lobby]
    polygon: [[8.6, 0.6], [10.9, 0.6], [10.9, 5.6], [8.6, 5.6]]
  - name: kitchen
    polygon: [[0.5, 17.9], [6.8, 17.9], [6.8, 20.4], [0.5, 20.4]]
  - name: meeting room
    polygon: [[0.5, 12.4], [6.8, 12.4], [6.8, 14.9], [0.5, 14.9]]
  - name: lecture hall
    polygon: [[9.75, 15.1], [17.45, 15.1], [17.45, 19.55], [9.75, 19.55]]
  - name: lab
    polygon: [[9.75, 19.75], [17.45, 19.75], [17.45, 22.2], [9.75, 22.2]]
  - name: server room
    polygon: [[11.1, 10.6], [17.4, 10.6], [17.4, 12.2], [11.1, 12.2]]
  - name: library
    polygon: [[9.75, 24.4], [17.45, 24.4], [17.45, 27.8], [9.75, 27.8]]
