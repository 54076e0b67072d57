# A fourth held-out set of descriptive and alias commands for the one-shot objects (issue #23),
# written on 2026-12-25 after oneshot9_descriptive_fresh2.yaml's one use and before any change
# tuned on that file's errors; used once, for the reported numbers (right 0.889, wrong 0.022,
# unknown rejected 0.900), and a development set from then, like the other four (the classifier
# has dropped clauses of what is not wanted since, after its errors were read).  Its author had
# read fresh2's errors (compounds such as "pen holder", things that go with an object such as
# "teapot"), so some unknowns are of those kinds; it was written as a user would ask, not from the
# training words.  Never trained on: `lfd train prompt` leaves any training sentence equal to one
# of these out.  `unknown`: objects that are NOT registered, many of them near misses of
# registered ones (they must be rejected).
known:
  nut:
    - get me a nut for this bolt please
    - the hex nut that fell on the floor
    - i need a small hexagonal nut
    - give me that nut, the metal one
    - could i get the six-sided fastener
    - find me a nut that fits an m6 bolt
    - pass the nut over
    - bring the steel hex nut
    - that little threaded ring, hand it here
    - the nut goes on the end of the bolt, get it for me
  pen:
    - give me a pen to write with
    - hand me the biro, please
    - i need to write something down, get me a pen
    - the ballpoint on the desk
    - could you fetch me an ink pen
    - pass me the rollerball
    - a pen, quickly
    - something i can write my name with
    - bring over the blue ballpoint
    - get the pen so i can fill in this form
  eraser:
    - give me the eraser
    - pass me a rubber to fix this drawing
    - i have to rub out a line i drew in pencil
    - the pencil eraser from the pencil pot
    - hand me that white eraser
    - something to get rid of these pencil marks
    - could you bring the rubber
    - grab that india rubber for me
    - get me something to erase with
    - the block for rubbing out pencil
  screw:
    - hand me a screw
    - i need one more wood screw
    - pass me the phillips screw
    - give me a small screw for this hinge
    - the slotted screw on the bench
    - could you get a machine screw
    - fetch me a screw to fix the shelf
    - the little metal thing you drive into wood
    - one screw, please
    - bring a screw, not the screwdriver
  screwdriver:
    - give me the screwdriver
    - pass the phillips screwdriver
    - i need something to undo this screw
    - hand me the flathead, the one for slotted screws
    - the tool that turns screws
    - could you fetch a screw driver
    - get me something to tighten this screw with
    - the driver with the yellow handle
    - bring me a flat screwdriver
    - something to take this screw out
  spoon:
    - give me a spoon
    - hand me the teaspoon
    - i need something to stir my tea with before it goes cold
    - pass the soup spoon
    - the dessert spoon, please
    - could you get me a tablespoon
    - something to eat my yoghurt with
    - the spoon next to the cup
    - bring me a spoon to scoop the sugar
    - grab the metal spoon
  glue_stick:
    - give me the glue stick
    - pass the pritt stick
    - i need to glue this paper
    - hand me the glue
    - something to stick this label on
    - could you fetch the gluestick
    - the stick of glue on the desk
    - bring me something to paste this picture in
    - get the paper glue, please
    - grab the glue for the card
  usb_stick:
    - give me the usb stick
    - pass me the flash drive
    - i need to copy these files, get the memory stick
    - hand me the thumb drive with the slides
    - my usb key, please
    - could you bring the pen drive
    - something to put my photos on to take home
    - fetch the usb flash drive
    - get me the little drive that plugs into the laptop
    - grab the memory stick from the desk
  lip_corrector:
    - give me the correction pen
    - pass the tipp-ex
    - i need to cover this mistake in ink
    - hand me the white-out
    - the bottle of correction fluid, please
    - could you get the corrector
    - something to paint over my typo
    - fetch the liquid paper
    - bring me the roller of correction tape
    - the white pen that hides mistakes
unknown:
  - give me the pencil case
  - hand me the marker
  - pass me the felt tip pen
  - grab the whiteboard eraser
  - the paper clip, please
  - get me the stapler
  - hand me the hole punch
  - bring the scissors
  - pass me the sticky tape
  - fetch the glue gun
  - i need the superglue
  - give me the paintbrush
  - hand me the spanner
  - the hammer, please
  - get me a nail
  - pass me the washer
  - hand me the screw box
  - give me a bolt
  - bring the pliers
  - the drill, please
  - pass the ladle
  - hand me a knife
  - give me the coffee mug
  - get me the sugar bowl
  - fetch the whisk
  - hand me the chopsticks
  - the tea bag, please
  - pass me the phone
  - give me the mouse
  - hand me the memory card reader
  - the usb charger, please
  - grab the power bank
  - bring me the remote control
  - give me the lipstick
  - pass me the nail polish
  - the toothbrush, please
  - something to open this bottle with
  - something to cut the paper with
  - the thing for hanging a picture on the wall
  - something to measure the table with
