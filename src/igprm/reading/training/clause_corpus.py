"""The generated clause corpus for :mod:`igprm.reading.clausemodel` (build time only).

``generate(n, seed)`` returns ``n`` distinct ``(clause, label, template_id)`` triples, the
same for the same seed. A clause is what the model reads: lower case, every known place
replaced by ``PLACE`` (sometimes "the PLACE", "PLACE area", "the PLACE room").

How a clause is made: a label's template (hundreds in all, written here by hand, each with
inline alternatives ``(a|b|)`` and slots ``{item}``) is expanded with random choices, then
wrapped in a register (a lead such as "heads up:", "could you", "first", "and then", a tail
such as "please", "today", "if you can") and, now and then, given one typo. Alternatives
hold the paraphrase diversity (verbs, nouns, states, loads, urgency phrasings); the slot
lists hold the open-ended vocabulary (items, people, events, hazards, topics).

The templates were written from how operators, nurses, warehouse and office staff talk,
never from the frozen reading benchmark (``igprm.bench``), which a test keeps apart.
"""

from __future__ import annotations

import hashlib
import random
import re
from pathlib import Path
from typing import Callable, Iterator

# ---------------------------------------------------------------------------------------
# slot vocabulary

SLOTS: dict[str, list[str]] = {
    "item": """parcel|package|keys|mail|post|letters|blood samples|samples|specimens|forms|paperwork|
        documents|files|folder|toolbox|tools|spare parts|batteries|charger|laptop|tablet|badge|keycard|
        linen|clean towels|bed sheets|gloves|masks|medication|meds|prescriptions|supplies|stationery|
        printer paper|toner|box|tote|bin|cleaning kit|lunch order|sandwiches|trays|uniforms|charts|
        patient notes|reports|invoices|delivery|order|scanner|radio|first aid kit|spare mop|
        visitor passes|id cards|bandages|syringes|test kits|lab results|x-rays|pharmacy bag|
        clipboard|laundry|empty crates|returns|stock|labels|manuals|headset|cables|adapter|
        lost property|envelope|sign-in sheet|drill|screws|filters|water bottles|snacks|menus""",
    "person": """the nurse|the receptionist|security|the guard|dr patel|sam|the manager|the supervisor|
        the technician|the porter|the pharmacist|the duty nurse|the foreman|the team lead|maria|tom|
        the chef|the librarian|facilities|it support|the cleaner|the charge nurse|reception|
        the shift lead|ahmed|the lab tech|the doctor|jenny|the courier|the storekeeper|the intern|
        the night manager|priya|the electrician|the visitor|mr jones|the head of department""",
    "event": """a meeting|an exam|a party|a fire drill|a presentation|a training session|an all-hands|
        a tour group|a delivery|surgery|a ceremony|a photo shoot|filming|a press conference|
        an interview|a class|a memorial service|a board meeting|a workshop|a stocktake|an audit|
        a conference call|a lecture|a yoga class|a vaccination clinic|a job fair|an inspection|
        a blood drive|a product demo|a team lunch|a christening|a recording session|a rehearsal""",
    "hazard": """a spill|a leak|broken glass|paint fumes|fumes|a gas leak|smoke|a puddle|water on the floor|
        oil on the floor|loose cables|scaffolding|ladders|wet paint|a forklift working|workmen|
        contractors|asbestos removal|a burst pipe|debris|a fallen shelf|an obstruction|a chemical spill|
        a wasp nest|a flood|standing water|a pallet in the way|exposed wiring|a hole in the floor|
        sawdust everywhere|a collapsed rack|ice on the floor|a trip hazard|glue drying|a broken tile|
        a mouse problem|an ants problem|a bad smell|loose floorboards|heavy machinery""",
    "state": """wet|still wet|soaking wet|slippery|really slippery|being mopped|being cleaned|closed|
        locked|shut|off limits|out of bounds|out of use|under repair|under renovation|
        under construction|being renovated|being painted|flooded|packed|crowded|heaving|busy|
        full of people|blocked|blocked off|cordoned off|taped off|sealed off|restricted|
        closed for maintenance|closed for cleaning|a mess|full of boxes|pitch dark|not safe|unsafe|
        hazardous|contaminated|quarantined|in lockdown|occupied|booked out|reserved|
        closed to robots|a no-go|a no-go zone|dangerous|being fumigated|being disinfected|
        being deep cleaned|being polished|being rewired|without power|out of order|jammed|
        chaos|overcrowded|rammed|swamped|full|not accessible|inaccessible|gated off|barricaded|
        roped off|fenced off|a building site|a construction zone|a hard hat area|mid-refit|
        staff only|authorised personnel only|sterile|in isolation|under quarantine|evacuated|
        too busy|like a sauna|freezing|covered in dust|full of smoke|closed off|not to be entered""",
    "fragile": """fragile|delicate|breakable|precious|very fragile|priceless|easily broken|brittle|
        irreplaceable|expensive and fragile|made of glass|really delicate""",
    "fragile_item": """vase|glass vials|test tubes|wine glasses|champagne flutes|porcelain plates|
        china cups|eggs|cake|wedding cake|chandelier|mirror|fish tank|light bulbs|lab glassware|
        ceramic bowls|pottery|sculpture|microscope|laptop screens|crystal decanter|picture frames|
        tablet screens|fine china|specimen jars|ornaments|the antique clock|stained glass panel""",
    "spill_item": """hot soup|hot coffee|coffee|tea|boiling water|a full tray of drinks|full cups|
        a jug of water|soup|hot drinks|a pot of tea|acid|chemicals|paint tins|oil|a bucket of water|
        a tray of lattes|melted wax|hot food|gravy|smoothies|a full bedpan|liquid nitrogen|bleach""",
    "passenger": """a patient|a sleeping baby|an elderly passenger|a sick patient|a sleeping patient|
        a newborn|an injured worker|a frail resident|a child|a pregnant woman|a patient after surgery""",
    "bulky": """oversized|bulky|wide|huge|massive|extra wide|enormous|giant|very big|awkward|
        over-wide|double-width|king-size|outsized|wide-bodied|hefty and wide""",
    "bulky_item": """load|pallet|crate|box|bed|hospital bed|sofa|cabinet|table|shelf unit|wardrobe|
        stretcher|couch|piano|desk|mattress|whiteboard|fridge|cage trolley|roll cage|display stand|
        conference table|generator|sheet of plywood|plasterboard|door panel|wide trolley|pallet of boxes|
        bunk bed|filing cabinet|christmas tree|gym machine|trailer|banner frame|vending machine""",
    "urgent_who": """the surgeon|the doctor|the patient|the customer|the client|the boss|the manager|
        the team|the nurse|icu|the emergency room|theatre|the ward|the lab|a&e|the paramedics|the ceo|
        the line|production|the dock|the driver|the crash team|the on-call doctor|the midwife|
        the pharmacy|the assembly line|the kitchen staff|the whole floor""",
    "urgent_what": """this|it|the delivery|the samples|the parts|the meds|the blood|the kit|the order|
        the package|these|the defibrillator|the results|the oxygen|the spare part|the stock""",
    "now": """now|right now|immediately|urgently|asap|straight away|this minute|at once|right away|
        yesterday|in the next five minutes|without delay|stat|as soon as possible|pronto""",
    "people": """kids|children|patients|visitors|people|pedestrians|elderly residents|toddlers|
        school kids|staff|students|shoppers|guests|residents|a crowd|wheelchair users|blind visitors|
        the cleaners|workers|runners""",
    "wheeled": """wheelchair|cart|trolley|agv|amr|wheeled robot|rover|delivery robot|mobile base|
        forklift|pallet jack|tug|autonomous cart|robot on wheels|four-wheeled robot|
        differential drive robot|roomba|scooter|wheeled base|drive unit|mobile cart|tugger|
        hospital trolley|food trolley|wheeled platform|robotic cart|delivery cart|powered wheelchair|
        wheelie bot|skid-steer robot|floor cleaner robot|transport robot""",
    "legged": """robot dog|quadruped|legged robot|biped|hexapod|walking robot|walker|four-legged robot|
        two-legged robot|six-legged robot|spot|anymal|humanoid|robodog|mechanical dog|dog robot|
        spider bot|legged platform|walking machine|quadruped robot|robotic dog|legged walker|
        bipedal robot|the dog|robot with legs|stepping robot|legged unit|walking bot""",
    "wide_adj": """wide|broad|spacious|roomy|open|big|main|wider|widest|broader|large|generous|ample|
        open-plan|airy|uncluttered|clear wide|main wide""",
    "narrow_adj": """narrow|tight|cramped|small|skinny|constricted|confined|slim|thin|narrower|
        tightest|poky|pinched|little|compact|close|snug|squeezed""",
    "way": """corridors|hallways|passages|aisles|routes|paths|areas|lanes|walkways|gaps|openings|
        spaces|spots|passageways|halls|alleys|bits|sections|ways|gangways|thoroughfares|doorways""",
    "slow_adv": """slowly|carefully|gently|cautiously|steadily|at a crawl|at walking pace|
        at a gentle pace|nice and easy|with care|safely|slow|softly|at a snail's pace|leisurely|
        delicately|at low speed|at a slow pace|with caution|unhurriedly|at a relaxed pace|smoothly""",
    "fast_adv": """quickly|fast|rapidly|swiftly|at full speed|as fast as possible|as quick as you can|
        at top speed|briskly|promptly|speedily|double quick|at pace|flat out|like lightning|
        full throttle|hastily|in a hurry|quick|at speed""",
    "goal": """goal|destination|end point|endpoint|target|finish|final point|end|goal point|
        goal position|target location|finish point|final destination|target point|goal location|
        drop-off point at the end|last stop|end of the route""",
    "time": """3 pm|noon|half past two|9 o'clock|ten|midnight|quarter past four|5:30|eleven sharp|
        8 am|lunchtime|the end of the shift|two o'clock|half nine|the top of the hour|1400 hours""",
    "floor": """second|third|ground|top|fifth|basement|first|fourth|mezzanine|lower ground""",
    "rel": """next to|beside|opposite|behind|in front of|across from|past|after|before|near|
        above|below|to the left of|to the right of|just past|round the corner from|adjacent to|
        on the other side of|beyond|alongside|down the hall from|two doors down from|just before|
        upstairs from|under|outside|left of|right of|by""",
    "rel_noun": """room|office|door|corridor|area|space|hallway|desk|cupboard|store room|bay|table|
        wing|bit|corner|alcove|booth|cubicle|stairwell|landing|side room|annexe|kitchenette|
        closet|unit|gate|room just|little room|passage|entrance""",
    "topic_food": """fast food|pizza|sushi|chocolate|coffee|broccoli|spicy food|fried chicken|pasta|
        curry|ice cream|kale|burgers|cheese|sugar|red meat|fruit|toast|soup|salad""",
    "topic_thing": """the stock market|the economy|my phone|the printer|the wifi|my laptop|the new
        software|the weather|the football season|the election|the traffic|my car|the train|
        the bus service|the budget|the price of petrol|the housing market|my garden|the telly|
        the company picnic|the new boss|the heating|the vending machine|the canteen menu|the news""",
    "topic_person": """my mum|my dad|my friend|my boss|my neighbour|my colleague|my sister|my son|
        my daughter|my brother|my wife|my husband|my uncle|the new guy|our manager|my flatmate|
        my cousin|my grandad|my gran|my partner|the intern|my teacher|the postman|my dentist""",
    "animal": """cat|dog|spider|horse|parrot|goldfish|hamster|rabbit|snake|cow|octopus|ant|beetle|
        centipede|elephant|penguin|kangaroo|tortoise|chicken|crab""",
    "sport": """football|tennis|cricket|rugby|golf|basketball|the marathon|the olympics|formula one|
        the darts|snooker|hockey|baseball|the cup final|the grand prix|boxing|cycling""",
    "city": """paris|london|tokyo|new york|berlin|madrid|rome|sydney|lisbon|dublin|cairo|toronto|
        mumbai|oslo|vienna|prague""",
}
SLOTS = {k: [w.strip() for w in v.split("|") if w.strip()] for k, v in SLOTS.items()}

# ---------------------------------------------------------------------------------------
# templates: label -> (register, template) pairs.  Registers: "cmd" (an instruction),
# "stmt" (a statement), "q" (a question), "bare" (taken as is).  {P} is a place mention.

AVOID = [
    # states of a place
    ("stmt", "{P} is {state}"),
    ("stmt", "{P} is (still|currently|now|) {state} (today|right now|at the moment|this morning|until further notice|all day|this week|for now|again|)"),
    ("stmt", "{P} (has been|was just|got) (closed|locked|shut|sealed off|cordoned off|taped off|flooded|blocked|roped off|evacuated|closed off)"),
    ("stmt", "{P} will be {state} (all day|until noon|until 3|for the next hour|till tonight|this afternoon)"),
    ("stmt", "the floor (in|of) {P} is (still|) (wet|slippery|being mopped|being polished|freshly waxed|soaked|covered in water)"),
    ("stmt", "the {P} floor is (still|) (wet|slippery|sticky|being polished|freshly mopped|drying)"),
    ("stmt", "(they've|they have|someone has|the cleaners have) just (mopped|waxed|polished|washed|cleaned) (the floor in|) {P}"),
    ("stmt", "(they're|they are|the cleaners are|someone is|housekeeping is|the crew is) (mopping|cleaning|painting|disinfecting|hoovering|vacuuming|scrubbing|repairing|rewiring|decorating|fumigating|renovating|refurbishing|stripping) {P}"),
    ("stmt", "(the cleaners|the painters|maintenance|facilities|the contractors|the builders|the electricians|the plumbers|workmen|the fire brigade|the police) (are|is) (in|working in|busy in|all over) {P}"),
    ("stmt", "there('s| is) {event} (going on|in progress|happening|on|taking place|underway|running|) in {P}"),
    ("stmt", "{event} is (underway|running|on|in progress|happening|going on) in {P}"),
    ("stmt", "{P} has {event} (right now|today|until noon|all day|this afternoon|at the moment|)"),
    ("stmt", "(they're|they are|we are|hr is|the board is|management is) (holding|running|having|hosting) {event} in {P}"),
    ("stmt", "{P} is (booked|reserved|taken|in use) for {event}"),
    ("stmt", "there('s| is| are) {hazard} in {P}"),
    ("stmt", "{P} has {hazard}"),
    ("stmt", "(watch out,|warning,|warning:|) {hazard} (all over|across|in|inside|throughout) {P}"),
    ("stmt", "{P} is (full of|covered in|littered with) (boxes|people|debris|water|dust|smoke|fumes|equipment|tools|pallets)"),
    ("stmt", "{P} is (packed|crowded|heaving|rammed|swamped|mobbed|chock-a-block|full) (with|of) {people}"),
    ("stmt", "(the|) {people} (are|have) (taken over|filled|crowded into|packed into|flooded) {P}"),
    ("stmt", "the (door|doors|entrance|gate|shutter) (to|of|into) {P} (is|are) (locked|jammed|broken|stuck|shut|bolted|alarmed)"),
    ("stmt", "(nobody|no one|no robots|robots are not|no unauthorised staff) (is|are|) (allowed|permitted|meant) (in|into|inside) {P}"),
    ("stmt", "{P} is (for|restricted to) (staff|authorised personnel|doctors|security|managers|clean room staff) only"),
    ("stmt", "(the|) (lights|power|heating|air conditioning|ventilation|lifts|sprinklers) (are|is) (out|off|down|broken|leaking) in {P}"),
    ("stmt", "(patients|the residents|the babies|the night shift|people) (are|is) (sleeping|resting|recovering|napping) in {P}"),
    ("stmt", "(the ceo|the director|a vip|the inspector|the minister|the royal visitor|the auditor) is in {P} and (doesn't|does not) want (to be disturbed|any interruptions|robots around)"),
    ("stmt", "{P} is (in lockdown|under quarantine|an infection risk|a sterile zone|an isolation area|a hard hat area|a construction site|a crime scene|a fire risk)"),
    ("stmt", "(security|the manager|facilities|the site lead|health and safety|the fire marshal|my boss) (says|said|told me) {P} is (off limits|closed|out of bounds|not safe|a no-go|shut)"),
    ("stmt", "{P} (isn't|is not) (safe|open|accessible|available|usable|passable) (today|right now|at the moment|this week|)"),
    ("stmt", "{P} (can't|cannot) be (used|entered|crossed|accessed) (today|right now|at the moment|)"),
    ("stmt", "we('ve| have) got {hazard} in {P}"),
    ("stmt", "{P} flooded (overnight|last night|this morning|again)"),
    ("stmt", "the (ceiling|roof|pipe|sprinkler|radiator|toilet|water tank) in {P} (is leaking|collapsed|burst|came down|is dripping)"),
    ("stmt", "(a|the) (forklift|cleaning machine|floor scrubber|crane|cherry picker|lorry|tractor) is (working|operating|parked) in {P}"),
    ("stmt", "{P} smells (of|like) (paint|bleach|gas|smoke|chemicals|burning)"),
    ("stmt", "(the alarm|an alarm|the fire alarm) (is going off|went off|is sounding) in {P}"),
    ("stmt", "there('s| is) (no access|no entry|a closure|a lockdown|a cordon|a barrier|a blockage|a queue|a crowd) (in|at|to) {P}"),
    ("stmt", "{P} is closed (for|due to) (cleaning|repairs|maintenance|a private event|an inspection|refurbishment|a leak|staff training|stocktaking)"),
    ("stmt", "(someone|a visitor|a patient|the porter|a kid|somebody) (dropped|spilled|smashed|broke|knocked over|tipped over) (a|the|some) (jar of pickles|bottle of wine|tray of food|bucket|box of screws|vase|paint tin|coffee|glass jar|carton of milk) in {P}"),
    ("stmt", "{P} is (really|very|too|so|way too|) (noisy|loud|smoky|dusty|stuffy|hot|chaotic|cluttered|messy|dirty|grimy|greasy) (today|right now|at the moment|)"),
    ("stmt", "{P} (stinks|reeks|is a tip|is a disaster zone|is a bomb site|is chockers|is chock full)"),
    ("stmt", "(the|) (infection control|security|the fire brigade|facilities|the police|management|hr) (closed|shut|locked down|sealed|evacuated|cordoned off) {P}"),
    ("stmt", "(no robots|no entry|no access|no trolleys|nobody|no one) (past|beyond|in|through|into) {P} (today|right now|until further notice|)"),
    ("stmt", "(they've|they have|someone has) (closed|shut|locked|blocked|roped off|taped off|fenced off) {P}"),
    ("stmt", "{P} (is getting|got|has been) (cleaned|painted|mopped|fumigated|refurbished|rewired|retiled) (today|this morning|right now|as we speak)"),
    # explicit
    ("cmd", "(avoid|stay out of|keep out of|keep away from|steer clear of|stay clear of|stay away from|skip|bypass|dodge|shun) {P}"),
    ("cmd", "(avoid|stay out of|keep out of|keep away from|steer clear of) {P} (at all costs|completely|entirely|no matter what|today|this time|if possible|)"),
    ("cmd", "(don't|do not|never|please don't|try not to|make sure not to|you mustn't) (go|drive|roll|walk|cut|pass|travel|wander|head) (through|into|near|via|past|across|inside) {P}"),
    ("cmd", "(don't|do not|never) (enter|cross|use|visit|touch|set foot in) {P}"),
    ("cmd", "(go|route|plan|drive|head|navigate) around {P}"),
    ("cmd", "give {P} a wide berth"),
    ("cmd", "keep the robot (out of|away from|clear of) {P}"),
    ("cmd", "no (going|driving|cutting) through {P}"),
    ("cmd", "under no circumstances (enter|go through|cross) {P}"),
    ("cmd", "make sure you (avoid|stay out of|keep clear of|steer clear of|don't enter) {P}"),
    ("cmd", "(route|plan|pick|find|choose) a (path|route|way) (that avoids|that skips|away from|that stays out of|that doesn't touch) {P}"),
    ("stmt", "i (don't|do not) want (it|the robot|you) (anywhere near|going through|in|near|passing through) {P}"),
    ("stmt", "{P} (should|must|needs to|has to) be avoided"),
    ("stmt", "{P} is (a no-go|off limits|out of bounds|forbidden|banned|a restricted area|not an option) (for you|for robots|today|)"),
    ("stmt", "{P} is (a no go|no go|a no-go area|strictly off limits)"),
    ("bare", "(instead of|rather than|not|but not|and not|anything but|anywhere but|except|other than|never) {P}"),
    ("bare", "not (through|via|past|into|near) {P}"),
    ("bare", "(but|and) (definitely|absolutely|) not (through|via|past) {P}"),
    ("bare", "(avoiding|skipping|bypassing|dodging|missing out) {P}"),
    ("cmd", "(avoid|stay out of|keep out of|steer clear of) (both|) {P} and {P}"),
    ("stmt", "{P} and {P} are (both|) (closed|off limits|out of bounds|wet|locked|being cleaned)"),
    ("cmd", "keep (well|) (clear|away) of {P}"),
    ("cmd", "stay (out|away) of {P} (please|thanks|for now|until lunch|)"),
]

VIA = [
    ("stmt", "(my|the|our|your) {item} (is|are) in {P}, (bring|fetch|grab|get|collect) (it|them|that)"),
    ("cmd", "(swing|go|head|nip|pop) (round|over|across|down|up) to {P} (and|to) (grab|get|collect|pick up|drop off) (my|the) {item}"),
    ("cmd", "(drop|come|stop|swing) by {P} for the {item}"),
    ("bare", "(the|a|my) ({item}|pharmacy|post|mail|coffee|delivery) (run|round|drop)(:| to| at|) {P}"),
    ("cmd", "(collect|pick up|grab|fetch|get|retrieve|pick) the {item} from {P}"),
    ("cmd", "(collect|pick up|grab|fetch|get) the {item} (from|at) {P} (on the way|en route|as you go|on your way|first|before you go|before the goal|along the way|)"),
    ("cmd", "(deliver|take|bring|carry|drop|send|run) (the|these|this|those|a|some) {item} (to|over to|down to|up to|across to) {P}"),
    ("cmd", "(drop off|drop|leave|put|deposit|unload) the {item} (at|in|with) {P}"),
    ("cmd", "(leave|hand|give|pass) the {item} (with|to) {person} (at|in) {P}"),
    ("cmd", "(call in|stop|stop off|pull in|drop in|check in) at {P}"),
    ("cmd", "(swing|stop|drop|pop|nip|call) by {P}"),
    ("cmd", "(swing|go|drive|roll|head|pass|nip) (past|by) {P}"),
    ("cmd", "(pop|nip|duck|head|go) into {P} (and|to) (grab|pick up|collect|drop off|get) the {item}"),
    ("cmd", "(check on|look in on|check in at|look in at|check up on|inspect|visit) {P}"),
    ("cmd", "(go|pass|cut|head|drive|roll|walk|travel|move|route|swing) through {P}"),
    ("cmd", "(go|travel|route|head|drive|pass) (via|by way of) {P}"),
    ("cmd", "(make|do) a (stop|quick stop|detour|pit stop) (at|in|via|through) {P}"),
    ("cmd", "(include|take in|fit in|add) {P} (on the way|on the route|in the route|as a stop|)"),
    ("cmd", "(go|head|move|drive|make your way|proceed|roll|get) (to|over to|down to|up to|across to|on to) {P}"),
    ("cmd", "(visit|stop at|call at|go to) {P} (first|on the way|before anything else|before heading back|en route|along the way|)"),
    ("stmt", "{person} (in|at) {P} is (waiting for|expecting|needs|asked for|wants) the {item}"),
    ("stmt", "{P} (needs|is expecting|ordered|asked for|is waiting on|requested|is short of|has run out of) (the|more|some|) {item}"),
    ("stmt", "the {item} (is|are) (waiting|ready|sitting|due for pickup|ready for collection) (at|in) {P}"),
    ("stmt", "{person} (at|in) {P} has (a parcel|something|the {item}|a delivery|a box) for (you|the robot|us)"),
    ("stmt", "(there's|there is) a (parcel|delivery|package|box|bag|pickup) (waiting|to collect|for you|to pick up) (at|in) {P}"),
    ("stmt", "(we|i) need (the|) {item} (dropped off|delivered|taken|brought) (at|to) {P}"),
    ("stmt", "(we|i) need you to (stop by|go through|visit|call in at|swing by|pass through) {P}"),
    ("cmd", "(get|obtain|collect|pick up) (a signature|the sign-off|a stamp|approval|the key|a badge) (from|at) {P}"),
    ("bare", "(then|and then|after that|next|afterwards|followed by|and|first|second|finally|lastly|then on to|on to) {P}"),
    ("bare", "{P} (first|next|after that|then|and then|on the way)"),
    ("bare", "(via|through|by way of|past|by) {P}"),
    ("bare", "(first|) {P} (then|and then|,) {P}"),
    ("cmd", "(go|head|pass) (via|through) {P} and {P}"),
    ("cmd", "(stop|call) at {P} (and then|then) {P}"),
    ("cmd", "(the|your) (first|next|second|last|only) stop is {P}"),
    ("stmt", "(the|your) route (should|must|needs to) (go|pass) (through|via|by) {P}"),
    ("cmd", "(make sure you|remember to|don't forget to|be sure to) (go through|pass through|stop at|visit|call in at|swing by) {P}"),
    ("cmd", "(route|take) (it|the robot|the cart|yourself) (via|through|past) {P}"),
    ("cmd", "(return|take back|bring back) the {item} to {P}"),
    ("cmd", "(restock|refill|replenish|top up) (the|) {item} (in|at) {P}"),
    ("cmd", "(empty|collect) the (bins|recycling|waste|laundry|sharps bin) (in|at|from) {P}"),
    ("cmd", "(top up|restock|service|check) the (printer|vending machine|supplies|first aid box|coffee machine) in {P}"),
    ("cmd", "(read|check|scan) the (meter|gauges|thermostat|stock levels) in {P}"),
    ("cmd", "(pay|make) a (visit|call) to {P}"),
]

PLACE_OK = [
    ("stmt", "{P} is (open|dry|clear|fine|safe|accessible|available|usable|unlocked|passable|free) (again|now|once more|as of now|from now on|today|)"),
    ("stmt", "{P} (has|have) (reopened|been reopened|been cleaned|dried out|dried|been cleared|been unlocked|been tidied|been fixed|been repaired|cleared out|emptied)"),
    ("stmt", "{P} reopened (this morning|an hour ago|today|just now|)"),
    ("stmt", "the (meeting|event|exam|party|cleaning|painting|repair work|maintenance|training|presentation|fire drill|inspection|mopping|work) in {P} (is over|has finished|is done|ended|wrapped up|finished early|is finished|is complete)"),
    ("stmt", "(the cleaners|the painters|the workmen|the contractors|the builders|maintenance|everyone) (have|has) (finished|left|gone|cleared out) (in|from|) {P}"),
    ("stmt", "the (spill|leak|mess|puddle|glass|debris|obstruction|blockage) in {P} (has been|was|got) (cleaned up|mopped up|sorted|fixed|dealt with|cleared|removed)"),
    ("stmt", "{P} is no longer (closed|off limits|wet|blocked|restricted|out of bounds|being cleaned|a problem|locked|crowded|busy)"),
    ("stmt", "{P} (isn't|is not|ain't) (closed|wet|blocked|off limits|locked|busy|crowded|restricted) (any more|anymore|now|after all)"),
    ("cmd", "you (may|can|are allowed to|are free to|have permission to|are cleared to|could) (go|pass|cut|drive|roll|travel|head) through {P} (now|again|if you want|if needed|if you like|)"),
    ("stmt", "(feel free|it's ok|it is fine|it's alright|it's safe|no problem|it's fine|you're fine) to (go|pass|cut|head|drive) (through|across|into) {P}"),
    ("stmt", "(going|passing|cutting|driving) (through|across) {P} is (fine|ok|allowed|no problem|permitted|perfectly fine)"),
    ("cmd", "(there's |)no need to avoid {P} (any more|anymore|now|today|)"),
    ("cmd", "(don't|do not|no need to) worry about {P} (any more|anymore|now|)"),
    ("stmt", "{P} is (fine|ok|all good|no problem|good to go|sorted) (to cross|to go through|to pass|now|)"),
    ("cmd", "(forget|ignore|disregard|scrap) what i said about {P}"),
    ("cmd", "(ignore|disregard|forget) the (warning|notice|closure|earlier message|sign|alert) (about|for|on) {P}"),
    ("stmt", "(nobody|no one|they) (is|are|) (mopping|cleaning|painting|working in|using|blocking) {P} (any more|anymore|now|these days)"),
    ("stmt", "(the|) (cleaners|painters|workmen|crowd|visitors|people) (are|have) (gone|left|finished) (from|in|) {P} (now|already|)"),
    ("stmt", "{P} is (quiet|empty|deserted|calm|open to everyone) (now|again|at the moment|)"),
    ("stmt", "{P} is back (open|in use|to normal|in service|in action)"),
    ("stmt", "the (floor|floors) in {P} (is|are) (dry|dry now|dry again|fine again|safe again)"),
    ("stmt", "the (restriction|ban|closure|cordon|lockdown) (on|of|in|around) {P} (has been|was|is) (lifted|removed|over|cancelled)"),
    ("stmt", "(security|facilities|the manager|the fire marshal|health and safety) (says|said) {P} is (clear|fine|open|safe|ok) (now|again|)"),
    ("stmt", "{P} (got|has got|was given) the all clear"),
    ("cmd", "you (don't|do not|needn't|need not) (have to|need to|) (avoid|steer clear of|stay out of|keep away from) {P}"),
    ("cmd", "(don't|do not) (bother|worry about) (avoiding|skirting|going around) {P}"),
    ("stmt", "{P} (doesn't|does not) need to be avoided (any more|anymore|now|)"),
    ("stmt", "it's (fine|ok|alright|safe) (in|through) {P} (now|again|)"),
    ("stmt", "(good news|update|update:|fyi|ok so),? {P} is (open|clear|fine|dry|accessible) (again|now|)"),
    ("stmt", "{P} (is|was) only closed (yesterday|this morning|earlier), it's open now"),
    ("stmt", "the (door|gate|shutter) (to|of) {P} is (open|unlocked|fixed|working) (again|now|)"),
    ("cmd", "(going|cutting) through {P} (is|would be) (fine|ok) if (you need to|it's quicker|you have to)"),
    ("stmt", "{P} (can|may) be (used|crossed|entered) (again|now|today)"),
    ("cmd", "(you're|you are) (allowed|permitted|welcome|free|cleared) (in|into|through) {P} (now|again|)"),
    ("stmt", "{P} is (fine|ok|clear|open|safe) (to use|to enter|to drive through|for you|for robots|for traffic)"),
    ("cmd", "(you can|you may|feel free to|it's fine to|go ahead and) (use|enter|visit|cross|drive through|roll through|go into|pass|cut across) {P} (again|now|today|if you need to|)"),
    ("stmt", "(no|there's no|there is no) (problem|issue|restriction|ban|closure) (with|on|in) {P} (any more|now|today|)"),
    ("stmt", "{P} (has been|was|got) (cleaned|mopped|repaired|fixed|tidied|cleared|dried) (and is|so it's|and it's) (open|fine|usable|safe|ok) (again|now|)"),
    ("cmd", "(scratch|cancel|never mind|ignore) (that|the) (bit|part|warning|note) about {P}"),
    ("stmt", "(the|) {P} (closure|restriction|warning|cordon) (no longer applies|is over|is cancelled|has ended|is lifted)"),
    ("stmt", "{P} (isn't|is not) a problem (any more|anymore|now|today|)"),
    ("stmt", "(it's|it is) (okay|ok|fine|alright|safe) to (use|cross|enter|pass) {P} (now|again|today|)"),
    ("stmt", "(the|) ({event}|event|meeting|party) in {P} (got cancelled|was cancelled|was called off|is cancelled|has been postponed)"),
    ("stmt", "the (painters|cleaners|builders|electricians|crew) (are done|are finished|packed up|have packed up) in {P}"),
    ("stmt", "the (cordon|tape|barrier|barriers|signs|wet floor signs|cones|hoarding|fence) (around|in|at|outside|across) {P} (came down|has been taken down|has gone|were removed|have been taken away|is gone|are gone)"),
    ("stmt", "{P} (passed|has passed|got through) (its|the) (inspection|safety check|check|audit)"),
    ("stmt", "(they've|they have|the crew has|the police have|security has) (finished|wrapped up|packed up|left) (in|at|) {P}"),
    ("cmd", "(don't|do not|no need to) (fret|stress|panic|fuss) about {P}"),
]

WIDE = [
    ("stmt", "(mind,|watch out,|careful,|heads up,|) (that|this|the) {bulky_item} is a (big|huge|wide|massive|fat|chunky) one"),
    ("stmt", "(mind|watch) the {bulky_item}, (it's|it is) (huge|wide|massive|a big one|bulky|oversized)"),
    ("stmt", "(the|this|our|my) {bulky_item} is (wide|wider than the cart|too wide for the small doors|oversized|bulky|huge|massive|enormous|extra wide|very wide|awkward and wide|wider than usual|really wide|quite big)"),
    ("stmt", "(it's|it is|we're|we are|the robot is|you're|you are|the cart is) (carrying|transporting|taking|hauling|moving|towing|pulling|pushing) (a|an|the) {bulky} {bulky_item}"),
    ("stmt", "the {bulky_item} is wider than (the cart|the robot|usual|a normal door|the trolley|the base|the small doorways)"),
    ("stmt", "the (load|cargo|{bulky_item}) (overhangs|sticks out|juts out|hangs over|sticks out a lot) (on both sides|at the sides|past the edges|over the sides|either side)"),
    ("stmt", "(we're|we are|you're|you are|it's|it is) (moving|shifting|taking|carrying|delivering) a {bulky_item} (today|this time|over|across|)"),
    ("stmt", "(there's|there is) a (trailer|wide attachment|side rack|wide tray|big load|long ladder|wide frame) on (it|the robot|the cart|the back)"),
    ("stmt", "(it|the robot|the cart|the trolley|the load) (needs|wants|requires|will need) (lots of|plenty of|extra|loads of|a lot of|more) (room|space|clearance|width|elbow room|breathing room)"),
    ("cmd", "(keep to|stick to|use|take|prefer|go along|choose|favour|go down|follow|stay in|stay on) the {wide_adj} {way}"),
    ("cmd", "(avoid|stay out of|keep away from|don't use|skip|stay clear of|don't take|no) (the|) {narrow_adj} {way}"),
    ("cmd", "(keep|stay) (well|) (away|clear) (from|of) the walls"),
    ("cmd", "give (the|) (walls|shelves|obstacles|racks|furniture) a wide berth"),
    ("cmd", "(don't|do not|try not to|never) (brush|scrape|touch|hug|rub against|graze|clip) the (walls|shelves|sides|door frames)"),
    ("stmt", "{wide_adj} {way} (are best|please|only|are better|are preferred|are what we want|suit it better)"),
    ("cmd", "(go|plan|route) (for|through|along|via) the {wide_adj} (bits|parts|spaces|areas|{way})"),
    ("stmt", "(it|the robot|the cart|the load|the trolley) (won't|will not|can't|cannot|doesn't|does not) (fit|go|squeeze) through (the|) {narrow_adj} {way}"),
    ("stmt", "(the|) {narrow_adj} {way} (are|will be) too (tight|narrow|small) for (it|the load|this|the {bulky_item})"),
    ("cmd", "(no|don't go|don't try) squeezing through (the|) (gaps|small gaps|tight spots|narrow bits)"),
    ("cmd", "(keep|stay) in the (middle|centre) of the (widest|wide|big) (corridors|hallways|aisles)"),
    ("cmd", "(maximise|maximize|keep|leave) (the|) (clearance|space|room|distance from the walls) (around it|on both sides|)"),
    ("stmt", "(it|the robot) is (much|a lot|quite|way|) (wider|bigger|broader|fatter) than (usual|normal|it looks|the doors)"),
    ("cmd", "(take|choose|pick) the (roomiest|widest|broadest|most open|most spacious) (route|path|way|corridors)"),
    ("stmt", "(the|) (load|cargo|pallet) (is|are) (as wide as|nearly as wide as|wider than|the width of) (the door|a corridor|the aisle|a car)"),
    ("stmt", "(mind|watch) the width, (it's|it is) (a|an) {bulky} (load|one)"),
    ("stmt", "(it's|it is|this is) (a|an) (wide|big|bulky|oversized|huge|large|awkward|extra wide) (load|one|delivery|shipment|consignment)"),
    ("stmt", "(big|wide|bulky|oversized) (load|cargo|item) (on board|today|this time|coming through)"),
    ("cmd", "(make sure|check) there's (room|space|enough width|clearance) for the {bulky_item}"),
    ("stmt", "(the|) {wide_adj} {way} (are|is|would be|will be) (best|better|preferred|ideal|what we want|the way to go|good|perfect|fine|the safest bet)"),
    ("bare", "(not|never|no|nothing) (the|too|) {narrow_adj} (please|this time|today|though|for this one|)"),
    ("cmd", "(route|send|plan|take) (it|the robot|the cart|us) (along|through|down|via) the {wide_adj} {way}"),
    ("stmt", "(it|the robot|the load) (needs|wants|likes) (wide|broad|big|open|spacious) (spaces|corridors|routes|aisles)"),
]

NARROW = [
    ("cmd", "(squeeze|slip|thread|weave|sneak|wiggle|nip) through (the|any|) ({narrow_adj} gaps|gaps|tight spots|narrow bits|small openings|cracks|little gaps|{narrow_adj} {way})"),
    ("stmt", "(the|) {narrow_adj} {way} (are|is) (fine|ok|okay|no problem|alright|good|preferred|what we want|best)"),
    ("cmd", "(hug|follow|stay close to|keep close to|stick to|run along|keep near|stay near|skim|shadow) the (walls|wall|side walls|edges|sides)"),
    ("cmd", "(avoid|stay out of|keep away from|don't use|skip|stay clear of|no) the {wide_adj} (halls|corridors|spaces|areas|atriums|hallways|concourses|open areas|avenues)"),
    ("cmd", "(take|use|prefer|choose|keep to|stick to|go along|go down|go through|favour|pick) the {narrow_adj} {way}"),
    ("cmd", "(take|use) the (service corridor|back corridors|side passages|narrow back way|back alleys|back way|side corridors|staff corridors|cut-through between the racks)"),
    ("stmt", "(it|the robot|the cart) is (small|tiny|slim|compact|narrow|thin|skinny) enough for the (gaps|tight spots|narrow corridors|small aisles)"),
    ("cmd", "(keep|stay) (to|in) (the|) {narrow_adj} (spaces|spots|corners|lanes|aisles)"),
    ("stmt", "{narrow_adj} {way} (please|are best|will do|are great|suit it|are better|only)"),
    ("cmd", "(don't|do not|no need to|never) (avoid|worry about|shy away from|be afraid of) (the|) {narrow_adj} {way}"),
    ("cmd", "(don't|do not|no need to) (use|take|stick to) the {wide_adj} {way}"),
    ("cmd", "(stay|keep|go) (close|tight|right up) (to|against) the (walls|shelves|racks|wall)"),
    ("cmd", "(minimise|minimize|reduce) the (width|space|clearance) (of the route|you take|)"),
    ("stmt", "(big|wide|open|large|broad) (spaces|halls|areas|corridors) are (a no go|not ideal|too busy|off limits|not wanted|to be avoided)"),
    ("cmd", "(go|plan|route|keep) (through|along|for|via) the (tightest|narrowest|smallest|slimmest|thinnest) (gaps|passages|corridors|aisles|bits)"),
    ("stmt", "(a|the) (tight|narrow|cramped|snug) (fit|route|squeeze|passage) is (fine|ok|what i want|good)"),
    ("cmd", "(stay|keep) (out of|away from) the (open|wide|main|big) (spaces|areas|floor|concourse|halls)"),
    ("stmt", "(it|the robot|the cart|the bot) (can|will|should) (fit|squeeze|get|slip) through (the|) (small|tight|narrow|little) (gaps|spaces|doors|aisles|spots|openings)"),
    ("cmd", "(go|take|use|cut) (the|a) (tight|narrow|squeezed|cramped|slim) (way|route|path|line|cut) (between|through) the (shelves|racks|desks|boxes|aisles|tables)"),
    ("cmd", "(no need|don't bother|there's no need) (to|) (stick to|keep to|look for) (the|) {wide_adj} {way}"),
    ("cmd", "(stay|keep) (off|out of) the (main|big|wide|broad|open) (corridors|halls|thoroughfares|concourse|aisles) and (use|take) the (small|side|narrow|back) ones"),
    ("stmt", "(the|) (wide|big|broad|main|open) {way} (are|is) (busy|packed|crowded|full|congested|rammed) (so use the narrow ones|so go through the tight bits|today|)"),
    ("stmt", "(squeezing|slipping|threading) through (gaps|tight spots|the narrow bits|small openings) is (fine|ok|allowed|no problem)"),
    ("cmd", "(keep it|stay) (tight|compact|close in|narrow)"),
    ("cmd", "(take|follow) a (snug|close|tight) (route|path|line) (along|by|next to) the walls"),
    ("stmt", "(the|) {narrow_adj} {way} (are|is|would be|will be) (best|better|preferred|ideal|what we want|the way to go|good|perfect|handy)"),
    ("cmd", "(route|send|plan|take) (it|the robot|the cart|us) (along|through|down|via) the {narrow_adj} {way}"),
    ("stmt", "(it|the robot|this one) (likes|prefers|is happy in|is built for) (tight|narrow|small|cramped|snug) (spaces|corridors|gaps|spots)"),
]

CAREFUL = [
    ("stmt", "(it's|it is|we're|we are|the robot is|you're|you are) (carrying|transporting|taking|holding|moving|delivering) (a|some|the|) {fragile} {fragile_item}"),
    ("stmt", "(it's|it is|we're|we are|the robot is|you're|you are) (carrying|transporting|taking|holding|moving|delivering) {spill_item}"),
    ("stmt", "the {fragile_item} (is|are) {fragile}"),
    ("stmt", "the {fragile_item} (break|breaks|crack|cracks|smash|smashes|chip|chips) (easily|if you look at them|at the slightest bump|very easily)"),
    ("stmt", "(there's|there is|we have|it has|you've got) {spill_item} on (board|top|the tray|the cart|the robot|the back)"),
    ("stmt", "(there's|there is|we have|it has|you've got) {passenger} on board"),
    ("stmt", "(it's|it is|you're|you are) (carrying|transporting|moving|taking) {passenger}"),
    ("cmd", "(don't|do not|try not to|make sure you don't|never|careful not to) (spill|drop|jolt|shake|tip|bump|break|jostle|rattle|slosh|crack|knock over) (anything|it|the load|the drinks|the tray|the {fragile_item}|a drop|the cargo|the passenger)"),
    ("cmd", "(mind|watch out for|look out for|be careful of|watch for|keep an eye out for|be wary of) (the|) {people}"),
    ("stmt", "(there are|lots of|loads of|plenty of|there's a lot of|there'll be) {people} (about|around|everywhere|in the halls|on the floor|wandering around|today)"),
    ("cmd", "(go|move|drive|travel|proceed|roll|head|walk|take it|do it|go there|move along|)? {slow_adv}"),
    ("cmd", "(take|taking) it (easy|slow|steady|gently|nice and slow|easy on the way|one step at a time)"),
    ("stmt", "(no|there's no|there is no|absolutely no) (rush|hurry|need to hurry|need to rush|deadline|time pressure|pressure)"),
    ("cmd", "(don't|do not|no need to|there's no need to|you don't need to|you needn't) (rush|hurry|speed|race|zoom|go fast|break any records|push it|race around)"),
    ("bare", "(slow down|easy does it|gently does it|steady now|careful now|handle with care|safety first|careful|steady as she goes|slow and steady|softly softly|gently gently|go easy|slow it down|ease off|easy now|steady|slowly please)"),
    ("stmt", "(the|) floors? (are|is) (slippery|wet|icy|uneven|slick|greasy) (everywhere|throughout|all over|today|in the whole building|)"),
    ("stmt", "(we've|we have|you've|you have) got (all day|plenty of time|loads of time|time to spare|no deadline)"),
    ("stmt", "(time|speed) (isn't|is not|doesn't|does not) (important|an issue|matter|a concern|a priority) (today|here|)"),
    ("cmd", "(be|stay) (careful|cautious|gentle|extra careful|very careful|vigilant|on your guard|safe)"),
    ("cmd", "(put|make) safety (first|the priority|before speed)"),
    ("cmd", "(keep|hold) (the|your) speed (down|low|under control|to a minimum)"),
    ("cmd", "(go|move|travel) (no faster than|at no more than|at) (walking pace|a crawl|a snail's pace|half speed|low speed)"),
    ("stmt", "(safety|care|caution) (matters|is what matters|is the priority|comes first) (more than speed|here|today|)"),
    ("stmt", "(it's|it is|this is) (a|an) (delicate|fragile|precious|breakable|sensitive) (load|cargo|delivery|job|shipment)"),
    ("stmt", "(the|this) (cargo|load|delivery|shipment|package|box|tray) (is|contains|holds) ({fragile_item}|{spill_item}|something {fragile})"),
    ("stmt", "(the|) {fragile_item} (must|need to|have to|should) arrive in one piece"),
    ("cmd", "(treat|handle) (it|the load|this) like (eggs|glass|a baby|it's made of glass|porcelain)"),
    ("stmt", "(it|the robot|the cart) (wobbles|tips|is top-heavy|is unstable|rattles) (when it goes fast|at speed|easily|)"),
    ("cmd", "(please|just|) (go|move|drive|take it) (slow|slowly|gently|carefully|easy|steady) (with it|with this one|this time|on the way|today|around here|)"),
    ("bare", "(careful|gently|slowly|steady|easy)(,|) (please|now|though|robot|mate|with it|it's fragile|it'll break|it spills)"),
    ("stmt", "(it|the load|this|that|the box|the tray) (will|could|might|may) (break|spill|tip|smash|crack|fall over|topple) (if you go fast|if you rush|if you jolt it|easily|)"),
    ("stmt", "(precious|fragile|breakable|delicate|hot|liquid|spillable) (cargo|load|stuff|goods|items) (on board|today|inside|)"),
    ("stmt", "(we|i) (can't afford|don't want) to (break|spill|drop|damage|lose) (anything|it|this|the load)"),
    ("stmt", "(this|it) (is|contains) (glass|china|porcelain|crystal|hot liquid|boiling water|something fragile|something hot|something breakable)"),
    ("stmt", "(the|) (patient|baby|passenger|resident|child) (is|gets) (sore|frail|sick|asleep|nervous|travel sick|in pain)"),
    ("cmd", "(take|allow) (your|plenty of|all the) time (you need|)"),
    ("stmt", "(we're|we are|i'm|you're) in no (rush|hurry|great hurry)"),
]

RAPID = [
    ("stmt", "{urgent_who} (needs|wants|is waiting for|can't wait for|must have|is desperate for) {urgent_what} {now}"),
    ("stmt", "(we're|we are|i'm|i am|you're|you are|everyone is|they're) (late|running late|behind schedule|out of time|in a hurry|pressed for time|short on time|behind|way behind|really late)"),
    ("stmt", "(this|it) is (urgent|an emergency|time critical|time-critical|a priority|top priority|critical|a rush job|stat|life or death|really urgent|super urgent|high priority)"),
    ("bare", "(hurry|hurry up|quick|quickly|fast|rush|step on it|get a move on|chop chop|make it snappy|pronto|asap|as soon as possible|on the double|move it|go go go|full speed|full speed ahead|at full speed|as quick as you can|as fast as possible|look sharp|get cracking|hop to it|put your foot down|floor it|be quick|quick as you can|speed it up|faster)"),
    ("cmd", "(take|use|find|choose|pick|go) the (shortest|quickest|fastest|most direct|speediest) (route|path|way|line)"),
    ("cmd", "(don't|do not|no|never) (dawdle|hang about|waste time|slow down|dilly-dally|take your time|linger|hang around|loiter|faff about|stop for anything|dawdling)"),
    ("stmt", "every (second|minute|moment) (counts|matters)"),
    ("stmt", "(the|our|my|their) (meeting|surgery|operation|flight|train|delivery window|shift|slot|deadline|bus) (starts|leaves|closes|ends|is) in (five|two|ten|three|a couple of|a few) minutes"),
    ("bare", "(no time to lose|no time to waste|time is short|time is tight|the clock is ticking|time is of the essence|we're against the clock|it's a race against time|time's running out)"),
    ("stmt", "(they|he|she|we|the ward|the customer) needed (it|this|them) (yesterday|an hour ago|ten minutes ago|five minutes ago)"),
    ("cmd", "(go|move|drive|travel|get there|roll|head|run|do it|deliver it|take it|)? {fast_adv}"),
    ("cmd", "(get|be) there (fast|quickly|as soon as you can|in record time|asap|sharpish|before anyone else)"),
    ("cmd", "(minimise|minimize|cut|reduce|keep down) the (travel time|time|distance|journey time|trip time)"),
    ("cmd", "(don't|do not) (worry about|bother with) (being careful|going slow|safety margins), just (go|hurry|get there)"),
    ("stmt", "(speed|time) is (what matters|the priority|everything|critical|key) (today|here|)"),
    ("stmt", "(the|a) (patient|customer|client|surgeon|team|line|truck|driver|courier) (is|are) (waiting|standing by|on hold|getting impatient) (for it|for this|)"),
    ("stmt", "(it's|it is) (a|an) (emergency|code red|code blue|urgent delivery|rush order|express delivery|priority job|hot job)"),
    ("stmt", "(i|we) need (it|this|them|the {item}) (there|delivered) {now}"),
    ("cmd", "(cut|shave) (every|a few|) (corners|seconds|minutes) (where you can|if you can|)"),
    ("cmd", "(be|make it) (quick|fast|snappy|swift|speedy|prompt|rapid)"),
    ("stmt", "(the|our) (deadline|cut-off|slot) is (now|in two minutes|very soon|tight|looming)"),
    ("stmt", "(the|) (theatre|icu|a&e|the ward|the lab|the line) (is|are) (on hold|stopped|idle) (until|till) (this arrives|it gets there|we deliver)"),
    ("stmt", "(the|this) (delivery|job|run|order|request|errand|trip) is (urgent|time critical|a priority|an emergency|overdue|late|high priority|a rush)"),
    ("stmt", "(it's|it is|we're|we are|i'm) (urgent|in a rush|in a hurry|rushed off our feet|up against it|against the clock)"),
    ("bare", "(quick|fast|quickly|urgently|asap|hurry|hurry up|speed)(,|) (please|now|though|if you can|robot|mate|this time|today)"),
    ("cmd", "(please|just|) (be quick|hurry|rush|hurry up|go fast|step on it|get a wiggle on|look lively|be snappy)"),
    ("stmt", "(they|he|she|the ward|the nurse|the client|the site|the office) (need|needs|want|wants) (it|this|them) (fast|quickly|urgently|now|right now|asap|in a hurry|straight away)"),
    ("bare", "(as|so) (quick|quickly|fast|soon) as (you can|possible|you're able|you can manage)"),
    ("bare", "(no|zero) (dawdling|hanging about|messing about|time wasting|hanging around|faffing)"),
    ("stmt", "(i'm|we're|they're|everyone's) (waiting|in a rush|desperate|panicking|tapping their feet) (for it|for this|here|)"),
    ("cmd", "(run|dash|race|zoom|speed|bolt|sprint|whizz|hurtle|rush|scoot|hare|pelt) (there|over|down|across|to it|along|back)"),
    ("stmt", "(the|) (patient|customer|surgeon|driver|team) (has|have) been waiting (for ages|an hour|too long|all morning)"),
    ("bare", "(put some pep in it|get your skates on|look lively|pick up the pace|speed things up|don't hang about|at the double|put your foot down|like the wind|sharpish|make haste|hurry along|get a shift on|get a wriggle on|chop-chop|quick smart|double time|go like the clappers|move your bum|no slacking|pedal to the metal|giddy up|shake a leg|snap to it|on the hop)"),
    ("stmt", "(we|they|i|you) (can't|cannot) (afford|wait) (any delay|to wait|long|for long|a minute longer)"),
    ("stmt", "(the|) (clock|meter|timer) is (running|ticking|against us)"),
]

WHEELED = [
    ("stmt", "(it's|it is|this is|we're using|we are using|today it's|the job is for|we've got|we have) (the|a|our|one of the) {wheeled}"),
    ("cmd", "(send|use|plan for|take|dispatch|deploy|route|plan it for|plan the route for|go with) (the|a|our) {wheeled}"),
    ("stmt", "(it|the robot|the unit|the bot|this one) (has|runs on|rolls on|moves on|is on|drives on) (wheels|four wheels|castors|three wheels|two wheels|big wheels|small wheels)"),
    ("stmt", "(it|the robot|the machine) (can't|cannot|is unable to|won't be able to) (climb|do|manage|handle|go up|take|step over) (steps|stairs|kerbs|ledges)"),
    ("stmt", "(the|a|our) {wheeled} is (doing|taking|on|handling) (this|it|the job|this one|duty|the run)"),
    ("stmt", "{wheeled} (this time|today|for this one|again)"),
    ("stmt", "(a|the) (wheelchair user|person in a wheelchair|patient in a wheelchair) (will be|is) (using it|travelling|coming along|on the route)"),
    ("bare", "(no legs|not the dog|not the legged one|not the walker) (this time|today|), (it's|use) the {wheeled}"),
    ("stmt", "(it|the robot) (rolls|drives|wheels) (everywhere|around|along)"),
    ("bare", "(the|a|our|) {wheeled}"),
    ("stmt", "(the|our) {wheeled} (will|can|is going to|should) (do|take|handle|manage) (it|this|the job|this one)"),
    ("stmt", "(today|this time|for this job|for this run) (it's|we use|we have|we're using) the {wheeled}"),
    ("bare", "{wheeled} (please|on this one|for this|for the job|if it's free)"),
    ("cmd", "(let's|we'll|we will) (use|send|take) the {wheeled}"),
    ("cmd", "(assign|give|hand) (it|this|the job|the run) to the {wheeled}"),
]

LEGGED = [
    ("stmt", "(it's|it is|this is|we're using|we are using|today it's|the job is for|we've got|we have) (the|a|our|one of the) {legged}"),
    ("cmd", "(send|use|plan for|take|dispatch|deploy|route|plan it for|plan the route for|go with) (the|a|our) {legged}"),
    ("stmt", "(it|the robot|the unit|the bot|this one) (walks|has legs|has four legs|has six legs|steps over things|can climb stairs|climbs steps|uses legs|walks on four legs|has two legs)"),
    ("stmt", "(the|a|our) {legged} is (doing|taking|on|handling) (this|it|the job|this one|duty|the run)"),
    ("stmt", "{legged} (this time|today|for this one|again)"),
    ("cmd", "send the one (with legs|that walks|on legs|that climbs|with four legs)"),
    ("bare", "(no wheels|not the cart|not the wheeled one|not the trolley) (this time|today|), (it's|use) the {legged}"),
    ("stmt", "(it|the robot) (walks|trots|strides|steps|clambers) (everywhere|around|along|over things)"),
    ("bare", "(the|a|our|) {legged}"),
    ("stmt", "(the|our) {legged} (will|can|is going to|should) (do|take|handle|manage) (it|this|the job|this one)"),
    ("stmt", "(today|this time|for this job|for this run) (it's|we use|we have|we're using) the {legged}"),
    ("bare", "{legged} (please|on this one|for this|for the job|if it's free)"),
    ("cmd", "(let's|we'll|we will) (use|send|take) the {legged}"),
    ("cmd", "(assign|give|hand) (it|this|the job|the run) to the {legged}"),
]

GOAL = [
    ("cmd", "(head|go|proceed|continue|carry on|move|make your way|get|drive|roll|walk|travel|return|come|navigate|move on) (to|towards|on to|onto|over to|straight to|up to|down to) the {goal}"),
    ("cmd", "(take|bring|deliver|carry|ship|move) (it|the load|this|them|everything|the stuff|the cargo) to the {goal}"),
    ("cmd", "(end|finish|stop|end up|wrap up|arrive) at the {goal}"),
    ("bare", "(the|) (goal|destination|target|end point|finish)"),
    ("bare", "(go|go now|off you go|let's go|start|begin|move out|get going|on your way|start moving|away you go|proceed|carry on|go ahead|off we go|let's move|you can go|go on then|begin the route|start the run|set off|head off|get moving|lets roll|let's roll)"),
    ("cmd", "(just|simply|) (get to|reach|find your way to|make it to|arrive at) the {goal}"),
    ("stmt", "the {goal} is (where you finish|the final stop|the end|where it goes|the last stop)"),
    ("bare", "(then|and then|after that|finally|lastly|and|next|afterwards|then on to|and finally) the {goal}"),
    ("bare", "(to|towards|on to|straight to|back to) the {goal}"),
    ("cmd", "(plan|find|make|compute|work out|give me) a (route|path|way) to the {goal}"),
    ("cmd", "(navigate|route|drive|go) (from the start|from here) to the {goal}"),
    ("cmd", "get (there|going|to it)"),
    ("stmt", "(the|your) (destination|goal|target) is (marked|set|on the map|the usual one|already set)"),
    ("cmd", "(go|head|move|drive) (from a to b|there|over there|to the end|to the finish)"),
    ("cmd", "(then|and|now|next|finally|) (go|head|drive|roll|make your way|proceed|continue|carry on) (on|onwards|ahead|forward|straight on|as normal)"),
    ("stmt", "(the|your) (goal|destination|target|end point) (is|will be) (at the end|where i said|marked on the map|the usual place|the same as before)"),
    ("cmd", "(deliver|drop|leave|unload|drop off|put) (it|the load|the {item}|everything|them) at the {goal}"),
    ("cmd", "(once|when) you('ve| have) (done that|finished|got it|collected it), (go|head|move) (to|on to) the {goal}"),
    ("bare", "(the|) {goal} (please|next|last|after that|at the end|to finish)"),
    ("cmd", "(and|then) (finish|end) (there|at the end|up at the goal|the run at the goal)"),
    ("cmd", "(navigate|drive|go|travel) (to|towards) (the goal|your goal|the destination) (as normal|as usual|normally|like always|from here)"),
    ("cmd", "(get|bring|take) (it|yourself|the robot|the cart|the load) (over|down|across|) to the {goal}"),
    ("bare", "(off you pop|off you trot|toddle off|on your way|be off with you|go on then|let's get going|off to the goal|go for it then|on you go|scoot|off we go then|let's do this|hit the road)"),
    ("cmd", "(then|and then|after that|finally|) (just|) (go|head|carry on|continue) (to the end|home to the goal|to your goal|to the last point)"),
]

UNSUPPORTED = [
    ("cmd", "(keep|stay|drive|stick|hold|go) (to|on|) the (left|right) (side|hand side|) (of the (corridor|hallway|aisle|road|path|passage)|)"),
    ("bare", "(keep|stay|go|drive|bear|stick) (left|right) (please|always|at all times|in the corridors|)"),
    ("bare", "(left|right) (side|hand side|lane) (only|please|at all times)"),
    ("cmd", "(lift|elevator|stairs|escalator) to (level|floor) (1|2|3|4|one|two|three|minus one|b1|g)"),
    ("cmd", "(go|head) to level (1|2|3|4|one|two|three|minus one|b1)"),
    ("cmd", "(take|use|ride|get in|call|catch|go up in|go down in) the (lift|elevator|service lift|goods lift|freight elevator|passenger lift) (to the {floor} floor|up|down|)"),
    ("cmd", "(use|take|go up|go down|climb) the (stairs|staircase|stairwell|escalator|ramp|fire escape|back stairs)"),
    ("cmd", "(go|head|move) (up|down) to the {floor} floor"),
    ("cmd", "(go|head) (upstairs|downstairs|up a floor|down a floor|up one level|down two levels)"),
    ("cmd", "(follow|trail|go after|stay behind|tail|shadow) (me|the nurse|the porter|sam|the person in front|the yellow line|the signs|the line on the floor|the red arrows|that man|the cleaner|the guide|the green markings)"),
    ("cmd", "(wait|pause|hang on|hold on|stay|sit) (at|by|outside|in front of|next to) (the door|the lift|the entrance|the desk|the counter|{P}) (for (five|ten|two) minutes|until someone comes|until i call|for a bit|till i get there|)"),
    ("cmd", "(park|stop|wait|dock|stand) (in|at|outside|near) {P} (for (a while|ten minutes|an hour)|overnight|until further notice|till i come)"),
    ("cmd", "(park|stop|dock) (in|at|next to|by) the (charging station|charger|bay|corner|dock|loading bay|side)"),
    ("cmd", "(stop|pause|halt|wait) (for|) (thirty|ten|five|a few|sixty) (seconds|minutes) (at the end|when you arrive|halfway|there|at each door|)"),
    ("cmd", "(stop|halt) (when you get to|at) (the door|the crossing|every junction|each corner|the red line)"),
    ("cmd", "(open|close|shut|hold) the (door|doors|fire door|gate|hatch|window|shutter) (behind you|on the way|for people|)"),
    ("cmd", "(press|push|hit|ring) the (button|bell|buzzer|intercom|call button|doorbell)"),
    ("cmd", "(knock|ring the bell|buzz|announce yourself|say hello|say excuse me) (before you go in|when you arrive|at the door|)"),
    ("cmd", "(go|leave|set off|start|depart|head out|be there|arrive) (at|after|before|by) {time}"),
    ("cmd", "(don't|do not) (start|leave|go|set off) (before|until|till) {time}"),
    ("cmd", "(go|do it|do the run|set off|leave) (tomorrow|tonight|later|in ten minutes|after lunch|next week|in an hour|this evening|first thing tomorrow|on monday)"),
    ("cmd", "(be|keep|stay) (quiet|silent|quieter|as quiet as possible|discreet|low-key)"),
    ("cmd", "(keep|turn) the (noise|volume|music|fan) (down|low|off)"),
    ("cmd", "(beep|honk|sound the horn|play a tune|flash your lights|speak up|play music|sing|make a noise|chirp|ring your bell) (when you arrive|at corners|as you go|at the crossing|at each junction|)"),
    ("cmd", "(turn|switch) (on|off) your (lights|camera|speaker|headlights|beacon|siren|display)"),
    ("cmd", "(keep|leave) your (lights|camera|beacon|screen) (on|off)"),
    ("cmd", "(come|get|go|head) back (here|to base|afterwards|when you're done|to me|to the dock|to the start|home)"),
    ("cmd", "(return|go back) to the (dock|charger|base|start|charging station|depot|home position) (after|afterwards|when done|when finished|)"),
    ("cmd", "(charge|recharge|top up) (first|your battery|your batteries) (before you go|beforehand|first|)"),
    ("cmd", "(go|drive) around (twice|three times|in circles|the block)"),
    ("cmd", "(do|make) (a loop|two laps|three trips|a round trip|a patrol|a circuit|several runs)"),
    ("cmd", "(patrol|sweep|guard|monitor|scan) the (floor|building|area|perimeter|corridors)"),
    ("cmd", "(take|snap|record) a (photo|picture|video|scan) of (the shelves|the room|the door|the meter|everything)"),
    ("cmd", "(go|drive|move) (backwards|in reverse|sideways|in a zigzag)"),
    ("cmd", "(reverse|back) into the (bay|space|corner|dock)"),
    ("cmd", "(face|turn to face|point at|turn towards) the (door|wall|window|camera|exit)"),
    ("cmd", "turn (around|round) (at the end|when you get there|twice|)"),
    ("cmd", "(enter|go in|come in|exit|leave|go out) (through|by|via) the (back door|side door|north entrance|main entrance|fire exit|rear gate|loading door|staff entrance)"),
    ("cmd", "(stay|keep|drive) (on|in) the (marked lane|yellow path|pedestrian walkway|cycle lane|carpet|tiles|painted line|green lane)"),
    ("cmd", "(use|take) the (pedestrian crossing|zebra crossing|marked crossing|footbridge)"),
    ("cmd", "(give way|yield) to (everyone|forklifts|pedestrians at the crossing|traffic from the left)"),
    ("cmd", "(overtake|pass) (the cleaner|slow walkers|other robots) on the (left|right)"),
    ("cmd", "(go|travel|drive) in (single file|convoy|formation) (with the others|behind the other robot|)"),
    ("cmd", "(wait|queue|hold back) (for|behind) the (other robot|lift|cleaner|trolley|forklift) (to pass|to clear|)"),
    ("cmd", "(scan|show|present|tap) your (badge|card|pass|qr code) (at|on) the (door|reader|gate)"),
    ("cmd", "(keep|stay|remain) (a metre|two metres|50 cm|close) behind (me|the nurse|the person ahead)"),
    ("stmt", "(the|) (lift|elevator) (is|should be) (how you get there|the way up|the way to go|your route)"),
    ("cmd", "(arrive|get there) (exactly|no earlier than|no later than|at) {time}"),
    ("cmd", "(tell|notify|text|message|ping|call) (me|the nurse|security|the supervisor|reception) when you (arrive|get there|leave|are done|set off)"),
    ("cmd", "(log|record|report) (your|the) (route|time|arrival|progress) (when you finish|as you go|afterwards|)"),
]

OFFTOPIC = [
    # questions
    ("q", "what('s| is) the (weather|time|date|score|capital of france|meaning of life|best pizza in town|password for the wifi|weather like|forecast|exchange rate|news today|plan for lunch|dress code)( today| tomorrow| like|)"),
    ("q", "how (many|much) (legs does a {animal} have|seats does a minibus have|days are in a leap year|is a coffee|sugar is in a coke|people live in {city}|does it cost|time do we have left in the meeting|calories are in a banana|goals did they score)"),
    ("q", "how (old|tall|far|big|heavy|deep|long|fast) is (mount everest|the eiffel tower|the moon|a blue whale|the sun|{city}|the river|the ocean|a cheetah|light|sound|the queen|your battery)"),
    ("q", "who (is|was|won|invented|wrote|painted|discovered) (the president|the match|the election|the telephone|hamlet|the mona lisa|penicillin|the world cup|the first car|the wheel|the last race|the lottery)"),
    ("q", "when (is|does|did|was) (the next holiday|the match on|the canteen open|christmas|the meeting|the shop shut|the last bus|the party|payday|the train due|the wedding)"),
    ("q", "why (is the sky blue|do cats purr|do people yawn|does it always rain|is the printer broken|is the coffee so bad|is my code not working|do birds fly south|is everyone so tired|did the meeting run over)"),
    ("q", "(can|could|would) you (tell me|explain|help me with|remind me|show me|teach me) (a joke|the news|my homework|the rules of {sport}|how to bake bread|the time|how you work|what a {animal} eats|about black holes)"),
    ("q", "do you (like|know|think|believe|enjoy|play|watch) ({sport}|music|cats|dogs|the news|in ghosts|me|pizza|that song|{topic_food})"),
    ("q", "is it (going to rain|true that {animal}s can swim|cold outside|lunch time yet|friday yet|safe to eat raw eggs|a holiday today)"),
    ("q", "(what|which) (time|day) (does|is) {P} (open|close|busy|shut|cleaned|booked)"),
    ("q", "is {P} (open|closed|busy|free|booked|available|nice|big|upstairs|far|heated) (today|now|on sundays|tomorrow|at the weekend|)"),
    ("q", "(who|what|how many people) is in {P} (right now|today|at the moment|)"),
    ("q", "(where|what) is {P}"),
    ("q", "(does|has) {P} (have|got) (a coffee machine|a printer|wifi|windows|a toilet|air con|a projector)"),
    ("q", "(how big|how old|how far away|how warm|how noisy) is {P}"),
    ("q", "are you (a robot|a real person|happy|tired|alive|ok|busy|listening|male or female|smart|there)"),
    ("q", "what('s| is) your (name|favourite colour|battery level|job|purpose|model number|opinion on {sport})"),
    ("q", "how are you (doing|today|feeling|)"),
    ("q", "(have|did) you (seen|watched|heard|read) (the match|the news|that film|the new series|the announcement|my keys|the game last night)"),
    ("q", "what (should|shall) i (have for lunch|wear tomorrow|watch tonight|cook for dinner|buy my mum|name my {animal})"),
    # statements about people, food, weather, sports, computers, money
    ("stmt", "{topic_person} (is|was|has been) (ill|on holiday|really funny|a great cook|getting married|moving house|learning french|annoyed|working late|at the dentist|in a good mood)"),
    ("stmt", "{topic_person} (likes|loves|hates|can't stand|prefers|is into|collects) ({topic_food}|{sport}|old films|gardening|knitting|jazz|video games|stamps|fishing|cats)"),
    ("stmt", "{topic_person} (drives|cooks|talks|types|eats|reads|walks|runs|sings) (like a maniac|too fast|really slowly|very carefully|so fast|all the time|in the morning|badly|beautifully)"),
    ("stmt", "{topic_food} is (unhealthy|delicious|overrated|expensive|my favourite|bad for you|good for you|too spicy|cheap here|amazing)"),
    ("stmt", "(i|we) (had|ate|love|fancy|want|made|ordered) {topic_food} (for lunch|yesterday|last night|today|at the weekend|)"),
    ("stmt", "(it's|it is|the weather is|outside it's) (raining|sunny|freezing|boiling|windy|snowing|grey|lovely|miserable|humid) (today|outside|again|this week|)"),
    ("stmt", "(the|) {sport} (was|is|will be) (great|boring|on tonight|cancelled|a close one|brilliant|on telly)"),
    ("stmt", "(our team|they|the home side|united|the reds|my team) (won|lost|drew|scored|played) (again|last night|three nil|on saturday|badly)"),
    ("stmt", "{topic_thing} (is|was|has been|keeps) (broken|slow|acting up|down|crashing|expensive|rubbish|fine|brilliant|going up|going down|confusing|jammed)"),
    ("stmt", "(i|we) (need|want|bought|got|lost|found|broke) (a new phone|a new laptop|my keys|my wallet|a new car|my glasses|some shoes|a coffee|a holiday)"),
    ("stmt", "(my|the) {animal} (has|had|is|eats|sleeps|likes) (four legs|six legs|eight legs|no legs|a cold|funny|all day|fish|on the sofa|the garden)"),
    ("stmt", "(a|the|my) {animal} (can|can't|cannot) (swim|fly|climb|run fast|walk backwards|jump)"),
    ("stmt", "(i'm|i am|she's|he's|we're) (going to|flying to|visiting|moving to|from) {city} (next week|in june|for christmas|soon|)"),
    # route words in another sense
    ("stmt", "(the stock market|prices|the polls|the exchange rate|the temperature|his mood|the share price) (had|made|took) a (wide|huge|narrow|sharp|rapid|sudden) (swing|dip|jump|fall|rise)"),
    ("stmt", "(i'm|i am|she's|he's|they're|my dad is|my mum is) (very|really|always|quite|) (careful|careless) with (money|their money|my money|his words|the budget|spending)"),
    ("stmt", "(he|she|my brother|my neighbour|the taxi driver|my uncle|our boss) drives like (a maniac|a lunatic|a snail|my gran|a racing driver)"),
    ("stmt", "(they|we|the team|labour|the conservatives|the home side) (won|lost) by a (narrow|wide|huge|tiny|slim) margin"),
    ("stmt", "(he|she|they|my friend|the striker) scored (a great|an amazing|a late|the winning|an own|a lucky) goal"),
    ("stmt", "(my|our|the company's|the team's) goal (for this year|this quarter|in life|) is (more sales|to get fit|to save money|to learn piano|growth|to retire early)"),
    ("stmt", "(my|our) (holiday|dream|favourite|next) destination is (spain|greece|{city}|the beach|the mountains|japan)"),
    ("stmt", "(life in the fast lane|time flies|the road to success|slow and steady wins the race|the wheels of justice turn slowly|a narrow escape|a wide range of options|broad shoulders|a tight budget|a careful plan) (is|are|was|) (exhausting|overrated|a cliche|hard|real|)"),
    ("stmt", "(rapid|fast|quick|slow) (weight loss|growth|inflation|internet|typing|service|reading|charging|food) is (dangerous|great|annoying|amazing|unhealthy|overrated|useful)"),
    ("stmt", "(she|he|my cousin|my dog|the baby) (walks|runs|crawls|talks|eats) (really fast|so slowly|everywhere|all day|on two legs now)"),
    ("stmt", "(the|this|that) (film|movie|book|show|song|album|game) (was|is) (too slow|fast paced|a bit narrow|wide ranging|careful and thoughtful|rapid fire|on wheels|about legs)"),
    ("stmt", "(i|we) (avoid|skip|steer clear of|stay away from) (sugar|dairy|gluten|social media|the news|caffeine|carbs|red meat|politics) (these days|now|completely|)"),
    ("stmt", "(i|we|she) went through (a tough time|a lot|a divorce|hell|the whole report|three coffees|the paperwork) (last year|this week|today|)"),
    ("stmt", "(the|my) (car|bike|skateboard|suitcase|office chair|pram) (has|needs|lost) (a flat tyre|new wheels|a wheel|four wheels|squeaky wheels)"),
    ("stmt", "(the|this) (table|chair|stool|spider|insect|robot in the film) has (three|four|six|eight|wobbly|long|short) legs"),
    ("stmt", "(the|my) (jeans|shirt|shoes|dress|collar|gloves) (are|is) too (tight|wide|narrow|loose|big|small)"),
    ("stmt", "(i|we|she) (need|needs|want|wants) to (lose weight|get fit|sleep more|learn to code|save money|read more|drink less coffee)"),
    # requests for other tasks
    ("cmd", "(write|draft|compose) (me|) (a poem|an email|a story|a report|a song|a cover letter|a tweet|a shopping list)( about {topic_food}| about {sport}| for my boss|)"),
    ("cmd", "(set|start|cancel) (an alarm|a timer|a reminder|the countdown) (for|at) {time}"),
    ("cmd", "(play|put on|turn up|skip) (some music|the radio|that song|my playlist|the news|a podcast|some jazz)"),
    ("cmd", "(order|book|get me|call) (a pizza|a taxi|lunch|a table for two|a flight to {city}|an uber|some flowers|a curry)"),
    ("cmd", "(call|ring|phone|text|email) (mum|the office|my wife|the plumber|the dentist|my boss|the bank|sam)"),
    ("cmd", "(translate|spell|define|summarise|explain) (this sentence|hello in french|the word serendipity|the report|quantum physics|this email)"),
    ("cmd", "(add|put) (milk|eggs|bread|coffee|batteries) (to|on) (the shopping list|my list|the order)"),
    ("cmd", "(turn|switch) (on|off) the (lights|heating|tv|kettle|air con|fan|oven) (in my flat|at home|in here|)"),
    ("cmd", "(tell|show) me (a joke|the news|the weather|the football scores|your favourite song|a fun fact|something interesting)"),
    ("cmd", "(remind me|don't let me forget) to (call mum|buy milk|take my pills|pay the rent|water the plants|book the dentist)"),
    ("cmd", "(calculate|work out|what is) (two plus two|15 times 7|the square root of 81|ten percent of 50|my tax)"),
    ("cmd", "(search|look up|google|find out) (the score|a recipe for {topic_food}|the capital of peru|cheap flights|the nearest pharmacy|his phone number)"),
    ("cmd", "(practise|practice) (your|my) (typing|spelling|french|maths|piano|handwriting)"),
    ("stmt", "(i|we) (had|have) lunch in {P} (yesterday|every day|on fridays|sometimes)"),
    ("stmt", "{P} has the (best coffee|nicest view|comfiest chairs|worst wifi|biggest windows|oldest carpet) (in the building|around|)"),
    ("stmt", "{P} was (built|painted|renovated|opened|designed) (in 1990|years ago|last century|by my uncle|a long time ago|in the sixties)"),
    ("stmt", "(i|we) (love|like|hate|miss) {P}"),
    ("stmt", "{P} (is|was) (named after|dedicated to) (the founder|a famous scientist|the old director|my grandad)"),
    ("stmt", "(the|) (coffee|food|music|wifi|heating|decor) in {P} is (great|awful|terrible|nice|cold|loud)"),
    ("stmt", "(i|we) (think|reckon|believe|heard) (that |)(aliens exist|it'll rain later|the shop is closing|the boss is leaving|prices will rise|tea is better than coffee)"),
    ("stmt", "(the|a) {animal} (is|are) (cute|scary|fast|slow|huge|tiny|my favourite animal|endangered|clever)"),
    ("stmt", "(water|ice|the earth|the sun|light|iron|gold) (boils|melts|is|orbits|travels|conducts|weighs) (at 100 degrees|round|a star|the sun|very fast|heat|a lot)"),
    ("stmt", "(paris|rome|london|tokyo|{city}) is (the capital of|in|a city in|the biggest city in) (france|italy|england|japan|europe|the world|asia)"),
    ("stmt", "(blah blah|la la la|lorem ipsum dolor sit amet|testing testing one two three|asdf|hmm interesting|the quick brown fox jumps over the lazy dog|mary had a little lamb)"),
    ("stmt", "(i|we|they|he|she) (think|thinks|thought|said|says) (that|) (the|) (movie|meeting|match|party|lecture|concert|dinner) (was|is) (great|boring|too long|fun|awful|amazing)"),
    ("q", "(what|how) (do you|did you|would you) (think|feel) about ({topic_thing}|{sport}|{topic_food}|the news|the new boss)"),
    ("q", "(have you|did you) ever (been to|visited|seen|tried) ({city}|{topic_food}|a {animal}|the sea|snow)"),
    ("stmt", "(my|our|the) (kids|children|team|class|family|dog) (are|is) (off school|on holiday|sick|growing up fast|doing great)"),
    ("stmt", "(my|the|our) (meeting|appointment|shift|lesson|interview|exam) (is|was) (at|on) ({time}|monday|friday|tomorrow)"),
    ("stmt", "(i|we) (need|have) to (finish|submit|write|review) (the report|my homework|the slides|an essay|the budget) (by friday|tonight|today|)"),
    ("stmt", "(the|a|my) (car|train|plane|ship|bike|bus|boat) (goes|went|can go|is) (really fast|slowly|faster than ever|at 200 mph|late again)"),
    ("q", "(how|where|when|why) (do|can|should) i (get a coffee|park my car|find a doctor|renew my passport|learn to swim|fix my bike)"),
    ("cmd", "(can|could) you (check|read|open|send|forward) (my|the) (email|messages|calendar|inbox|texts)"),
    ("q", "(who|what) (is|was) (your|my|the) (favourite|best|worst) ({sport}|film|song|food|team|player)"),
    ("stmt", "(nice|lovely|terrible|awful|weird) (weather|day|game|news|hat|shoes) (today|isn't it|we're having|)"),
    ("stmt", "({sport}|the match|the game|the film) (starts|kicks off|is on|begins) at {time}"),
    ("stmt", "(i'm|i am|we're|she's|he's) (hungry|tired|bored|cold|sleepy|stressed|excited|happy|fed up)"),
    ("stmt", "(the|our) (team|department|company|school) (has|had|won|lost) (a great year|an award|the contract|the bid|a big client)"),
    ("stmt", "(i'm|i am|we're|she's|he's|my wife is|my boss is) (thinking of|planning on|keen on|) (taking up|learning|trying|getting into) (running|yoga|the guitar|painting|swimming|climbing|chess|cycling|pottery|french|coding|baking)"),
    ("stmt", "(i|we|she|he) (ran|walked|cycled|drove|swam) (a marathon|ten miles|to work|home|the whole way|around the park) (yesterday|last week|this morning|on sunday)"),
    ("stmt", "(the|my|our) (sales|profits|numbers|scores|grades|rent|bills|salary) (went|are going|have gone|shot) (up|down) (fast|quickly|slowly|a lot|sharply) (this year|lately|again|)"),
    ("stmt", "(she's|he's|my dad is|my sister is|they're|the new guy is) (a|an) (careful|careless|fast|slow|reckless|nervous|excellent|terrible) (driver|cook|worker|reader|typist|runner)"),
    ("stmt", "(the|their|our) (wheels|legs|roof|bottom) (fell|dropped|came) (off|out of) (their|the|our) (campaign|plan|business|market|deal)"),
    ("q", "(anyone|does anyone|who) (fancy|fancies|want|wants) (a brew|a cuppa|coffee|lunch|a drink|cake|a biscuit)"),
]

FILLER = [
    ("bare", "(please|thanks|thank you|thank you so much|thanks a lot|thanks a bunch|many thanks|cheers|cheers mate|ta|ok|okay|okey dokey|alright|all right|right|right then|ok then|cool|sure|sure thing|no worries|if you can|if possible|if you could|when you get a chance|whenever you're ready|when you're ready|at your convenience|much appreciated|appreciate it|i appreciate it|hi|hello|hey|hey there|hi there|hello robot|hey robot|good morning|good afternoon|good evening|morning|evening|that's all|that's it|that is all|over and out|nice one|lovely|great|perfect|brilliant|excellent|splendid|good job|well done|awesome|if that's ok|if that's alright|if it's not too much trouble|if you don't mind|thanks in advance|thanks again|cheers buddy|much obliged|ta very much|you're a star|you're the best|bless you|good robot|kind regards|best wishes|regards|yes|yep|yeah|fine|very well|as usual|as always|like always|for me|for me please|if you would|would you mind|could you|can you|would you|kindly|please and thank you|pretty please|if you please|when possible|when convenient|no rush on the reply|um|uh|er|hmm|so|well|anyway|anyhow|ok robot|right robot|good|sounds good|go for it|yes please|of course|done|thanks robot|ta muchly|godspeed|take care|bye|see you later|see you|goodbye|later|good luck)"),
    ("bare", "(please|thanks|cheers|ok|ta) (robot|mate|buddy|pal|friend|then|again|so much|very much|a million|loads)"),
    ("bare", "(thanks|thank you|cheers) (for your help|for this|for doing this|in advance|so much for this|for helping out)"),
    ("bare", "(hi|hello|hey|morning|evening) (robot|there|again|team|everyone|buddy|mate|all)"),
    ("bare", "(if you can|if possible|when you can|if you have time|if you get a chance|whenever suits|no pressure)"),
    ("bare", "(ok|right|alright|so|well|now|okay) (then|so|here goes|listen|here's the thing|let's see)"),
    ("bare", "(okey doke|okie dokie|righto|right you are|gotcha|roger|roger that|copy that|understood|noted|will do|10-4|all good|no problem|no probs|cheers for that|thanks for that|ta for that|lovely stuff|spot on|champion|magic|smashing|ace|sweet)"),
    ("bare", "(thanks|thank you|cheers|ta) (very much|ever so much|kindly|loads|heaps|muchly|robot|buddy|again|mate)"),
]

RELATIVE = [
    ("stmt", "the {rel_noun} {rel} {P} is {state}"),
    ("cmd", "(avoid|stay out of|keep out of|steer clear of|keep away from) the {rel_noun} {rel} {P}"),
    ("cmd", "(go|pass|cut|head|drive) through the {rel_noun} {rel} {P}"),
    ("cmd", "(stop|call in|drop off the {item}|wait) at the {rel_noun} {rel} {P}"),
    ("cmd", "(collect|pick up|grab|fetch) the {item} from the {rel_noun} {rel} {P}"),
    ("cmd", "(deliver|take|bring) the {item} to the {rel_noun} {rel} {P}"),
    ("stmt", "there('s| is) {event} in the {rel_noun} {rel} {P}"),
    ("stmt", "the {rel_noun} {rel} {P} (is open again|has reopened|is fine now|is clear)"),
    ("cmd", "(visit|check on|go to|head to) the {rel_noun} {rel} {P}"),
    ("stmt", "(the area|the space|the corridor|the gap|the bit) between {P} and {P} is {state}"),
    ("cmd", "(avoid|go through|stop at|skip) (the area|the space|the corridor|the bit) between {P} and {P}"),
    ("stmt", "(the|that) {rel_noun} (next to|beside|behind|opposite) {P} (is|has) (off limits|locked|wet|a spill|busy)"),
    ("cmd", "(go|head|drive) to the (one|room|office|door) (next to|beside|opposite|behind|after|before) {P}"),
]

TEMPLATES: dict[str, list[tuple[str, str]]] = {
    "avoid_place": AVOID, "via_place": VIA, "place_ok": PLACE_OK, "wide": WIDE, "narrow": NARROW,
    "careful": CAREFUL, "rapid": RAPID, "wheeled": WHEELED, "legged": LEGGED, "goal": GOAL,
    "unsupported": UNSUPPORTED, "offtopic": OFFTOPIC, "filler": FILLER, "relative_place": RELATIVE,
}
#: Share of the corpus per label (normalised).
SHARES: dict[str, float] = {
    "avoid_place": 1.6, "via_place": 1.6, "place_ok": 1.1, "wide": 0.9, "narrow": 0.8,
    "careful": 1.1, "rapid": 1.1, "wheeled": 0.6, "legged": 0.6, "goal": 0.7,
    "unsupported": 1.3, "offtopic": 2.2, "filler": 0.5, "relative_place": 0.7,
}

# ---------------------------------------------------------------------------------------
# registers

LEADS = {
    "cmd": ["please", "could you", "can you", "would you", "i need you to", "we need you to", "kindly",
            "just", "ok so", "right,", "alright,", "so", "also", "and", "oh and", "hey robot,", "robot,",
            "listen,", "i'd like you to", "make sure you", "remember to", "try to", "be sure to",
            "first", "then", "and then", "after that", "next", "afterwards", "finally", "first of all",
            "to start,", "before that", "on the way", "lastly", "could you please", "would you please",
            "you should", "you need to", "you must", "you have to", "i want you to", "we'd like you to",
            "can you please", "ok,", "right then,", "now", "if you can,", "when you're ready,", "pls",
            "plz", "the robot should", "it should", "you'll need to", "go and", "i'd rather you",
            "we want you to", "today,", "this time,", "um,", "so basically", "just make sure to"],
    "stmt": ["heads up:", "heads up,", "fyi", "fyi:", "just so you know,", "note that", "apparently",
             "be aware", "be aware that", "i heard", "looks like", "it seems", "seems", "by the way,",
             "btw", "oh and", "also", "warning:", "just a heads up,", "keep in mind", "bear in mind that",
             "remember,", "remember that", "for info,", "and", "but", "so", "i think", "i believe",
             "we've been told", "i've been told", "i was told", "someone said", "reportedly",
             "as you know,", "in case you didn't know,", "note:", "update:", "quick note,", "ok so",
             "just to let you know,", "i should mention", "news flash:", "oh,", "right,", "mind you,",
             "to be clear,", "well,", "because", "since", "as", "given that"],
    "q": ["hey,", "quick question,", "so", "by the way,", "btw", "random question,", "just wondering,",
          "robot,", "um,", "oh,", "do you know", "tell me", "i wonder", "out of interest,", "can i ask,"],
    "bare": ["", "", "", "oh and", "and", "also", "just", "ok", "so", "right,"],
}
TAILS = {
    "cmd": ["please", "thanks", "if you can", "if possible", "for me", "today", "this time", "ok?",
            "cheers", "thank you", "when you can", "as usual", "if you don't mind", "now", "again",
            "as well", "too", "for me please", "ta", "if that's ok", "please and thanks"],
    "stmt": ["today", "right now", "at the moment", "so be aware", "just fyi", "i think", "apparently",
             "as far as i know", "fyi", "by the way", "just so you know", "this morning", "this afternoon",
             "again", "as usual", "i'm told", "i believe", "ok", "btw", "for now", "so heads up"],
    "q": ["?", "?", "by the way", "do you know", "?", "at all", "then", "anyway"],
    "bare": ["", "", "", "please", "thanks", "ok", "then", "too"],
}
#: Leads that want a bare verb after them, and first words that are not one.
MODAL_LEADS = frozenset({"could you", "can you", "would you", "i need you to", "we need you to", "kindly",
                         "i'd like you to", "make sure you", "remember to", "try to", "be sure to",
                         "could you please", "would you please", "you should", "you need to", "you must",
                         "you have to", "i want you to", "we'd like you to", "can you please", "the robot should",
                         "it should", "you'll need to", "go and", "i'd rather you", "we want you to",
                         "just make sure to", "please"})
NOT_AFTER_MODAL = frozenset({"you", "you're", "i", "we", "it", "it's", "the", "there", "there's", "no", "make",
                             "be", "don't", "do", "never", "under", "your", "forget", "going", "cutting",
                             "slow", "easy", "gently", "steady", "careful", "safety", "handle", "hurry",
                             "every", "time"})
#: Place mention forms (the reader writes PLACE for the name; articles and nouns may stay).
PLACE_FORMS = ["PLACE"] * 10 + ["the PLACE"] * 4 + ["PLACE area", "the PLACE room", "the PLACE area",
                                                      "PLACE room", "our PLACE", "that PLACE"]
KEYBOARD = {c: n for c, n in zip("qwertyuiopasdfghjklzxcvbnm",
                                 ["wa", "qe", "wr", "et", "ry", "tu", "yi", "uo", "ip", "o", "qs", "ad", "sf",
                                  "dg", "fh", "gj", "hk", "jl", "k", "x", "zc", "xv", "cb", "vn", "bm", "n"])}

#: The examples quoted in issue 22 and in the learned layer's brief (places written PLACE):
#: never generated, so that sentences others wrote from the same examples are never in the
#: training data verbatim (the frozen benchmark is kept apart by a test, not by this list).
ISSUE_EXAMPLES = (
    "the PLACE floor is still wet", "PLACE floor is still wet", "PLACE is locked", "the PLACE is locked",
    "PLACE is open again", "collect the parcel from PLACE on the way", "leave the keys with PLACE first",
    "leave the keys with security first", "pass by PLACE", "pass by PLACE instead of PLACE", "the crate is wider than the cart",
    "the surgeon needs this now", "the room next to PLACE is off limits", "is PLACE open",
    "how many legs does a spider have", "what's the weather like", "what is the weather like",
    "fast food is unhealthy", "keep to the left side of the corridor", "hurry but slow down in PLACE",
    "my cat has four legs", "the stock market had a wide swing", "i'm careful with money",
    "he drives like a maniac", "we're late", "then head to the goal", "take it to the destination",
    "keep out of PLACE", "you may go through PLACE", "collect the parcel", "the lab is open", "is the lab open", "stay out of the kitchen",
    "keep to the wide corridors",
)
_NORM = re.compile(r"[^a-z0-9 ]")


def norm(text: str) -> str:
    """``text`` for comparison: lower case, apostrophes and punctuation dropped, "the"
    before a place dropped, spaces collapsed."""
    t = re.sub(r"\bthe place\b", "place", text.lower().replace("'", ""))
    return " ".join(_NORM.sub(" ", t).split())


_EXCLUDED = frozenset(norm(t) for t in ISSUE_EXAMPLES)

_PUNCT = re.compile(r"[^\w\s]")
#: Digests (:func:`digest`) of clauses the overlap test found shared with the frozen reading
#: benchmark (stock phrases such as short questions): written by that test, never as text,
#: with ``IGPRM_WRITE_CLAUSE_BLOCKLIST=1``; a generated clause with one is dropped.
BLOCKLIST_PATH = Path(__file__).resolve().parent / "benchmark_blocklist.txt"


def overlap_form(text: str) -> str:
    """``text`` as the overlap test compares it: lower case, punctuation as spaces, spaces
    collapsed."""
    return re.sub(r"\s+", " ", _PUNCT.sub(" ", text.lower())).strip()


def overlap_clauses(text: str) -> list[str]:
    """The overlap forms of ``text``'s crude clauses (cut at , ; . ! ? :)."""
    return [c for c in (overlap_form(p) for p in re.split(r"[,;.!?:]", text)) if c]


def digest(form: str) -> str:
    """A short stable digest of an overlap form (blake2b, 8 bytes, hex)."""
    return hashlib.blake2b(form.encode("utf-8"), digest_size=8).hexdigest()


def blocklist() -> frozenset[str]:
    """The digests in :data:`BLOCKLIST_PATH` (empty when there is no file)."""
    if not BLOCKLIST_PATH.exists():
        return frozenset()
    return frozenset(line.split("#")[0].strip() for line in BLOCKLIST_PATH.read_text().splitlines()
                     if line.split("#")[0].strip())


def blocked(text: str, digests: frozenset[str]) -> bool:
    """Whether ``text`` or one of its crude clauses has a digest in ``digests``."""
    if not digests:
        return False
    return any(digest(f) in digests for f in (overlap_form(text), *overlap_clauses(text)))

_GROUP = re.compile(r"\(([^()]*)\)")
_SLOT = re.compile(r"\{([A-Za-z_]+)\}")


def expand(template: str, rng: random.Random) -> str:
    """``template`` with each ``(a|b|...)`` group (innermost first) replaced by one of its
    alternatives, each ``{slot}`` by a word of :data:`SLOTS` (``{P}`` by a place form), a
    trailing ``?`` of an optional part dropped, and spaces collapsed."""
    text = template
    while True:
        match = _GROUP.search(text)
        if match is None:
            break
        choice = rng.choice(match.group(1).split("|"))
        end = match.end()
        if end < len(text) and text[end] == "?":  # "(go|move)?": optional group
            end += 1
            choice = choice if rng.random() < 0.5 else ""
        text = text[:match.start()] + choice + text[end:]

    def slot(m: re.Match[str]) -> str:
        name = m.group(1)
        if name == "P":
            return rng.choice(PLACE_FORMS)
        return rng.choice(SLOTS[name])

    text = _SLOT.sub(slot, text)
    text = _SLOT.sub(slot, text)  # a slot word may name a slot ("the {fragile_item}")
    text = re.sub(r"\s+", " ", text).strip()
    text = re.sub(r"\s+([,?])", r"\1", text)
    return text.strip(" ,")


def typo(text: str, rng: random.Random) -> str:
    """``text`` with one word of four letters or more mistyped (a swap, drop, double or
    neighbouring key); ``PLACE`` is never touched."""
    words = text.split(" ")
    spots = [i for i, w in enumerate(words) if w.isalpha() and len(w) >= 4 and w != "PLACE"]
    if not spots:
        return text
    i = rng.choice(spots)
    w = words[i]
    k = rng.randrange(1, len(w) - 1)
    kind = rng.randrange(4)
    if kind == 0:
        w = w[:k] + w[k + 1] + w[k] + w[k + 2:]
    elif kind == 1:
        w = w[:k] + w[k + 1:]
    elif kind == 2:
        w = w[:k] + w[k] + w[k:]
    else:
        w = w[:k] + rng.choice(KEYBOARD.get(w[k], w[k])) + w[k + 1:]
    words[i] = w
    return " ".join(words)


def render(register: str, template: str, rng: random.Random) -> str:
    """One clause from ``template``: expanded, then now and then given a lead, a tail, a
    typo, or trailing punctuation."""
    text = expand(template, rng)
    if rng.random() < 0.35:
        lead = rng.choice(LEADS[register])
        if lead in MODAL_LEADS and text.split(" ", 1)[0] in NOT_AFTER_MODAL:
            lead = ""
        if lead:
            text = f"{lead} {text}"
    if rng.random() < 0.25:
        tail = rng.choice(TAILS[register])
        if tail == "?":
            text += "?"
        elif tail:
            text = f"{text} {tail}"
    if register == "q" and rng.random() < 0.6 and not text.endswith("?"):
        text += "?"
    elif register != "q" and rng.random() < 0.08:
        text += rng.choice(["!", ".", "!!", "..."])
    if rng.random() < 0.08:
        text = typo(text, rng)
    return text


def templates() -> Iterator[tuple[str, int, str, str]]:
    """Every template: (label, index, register, template)."""
    for label, table in TEMPLATES.items():
        for i, (register, template) in enumerate(table):
            yield label, i, register, template


def template_id(label: str, index: int) -> str:
    return f"{label}:{index}"


def generate(n: int = 60000, seed: int = 2026, *,
             keep: Callable[[str], bool] | None = None) -> list[tuple[str, str, str]]:
    """``n`` distinct (clause, label, template id) triples, deterministic in ``seed``; labels in
    :data:`SHARES` proportions, templates of a label drawn evenly. ``keep(template_id)``
    restricts the templates used (a held-out split by template). A clause drawn under two
    labels is dropped."""
    rng = random.Random(seed)
    block = blocklist()
    total = sum(SHARES.values())
    by_label: dict[str, list[tuple[int, str, str]]] = {}
    for label, i, register, template in templates():
        if keep is None or keep(template_id(label, i)):
            by_label.setdefault(label, []).append((i, register, template))
    seen: dict[str, tuple[str, str]] = {}
    clash: set[str] = set()
    for label in TEMPLATES:
        pool = by_label.get(label)
        if not pool:
            continue
        want = max(1, round(n * SHARES[label] / total))
        got, tries = 0, 0
        while got < want and tries < want * 20:
            tries += 1
            i, register, template = pool[tries % len(pool)] if tries <= len(pool) else rng.choice(pool)
            text = render(register, template, rng)
            if norm(text) in _EXCLUDED or blocked(text, block):
                continue
            if text in seen:
                if seen[text][0] != label:
                    clash.add(text)
                continue
            seen[text] = (label, template_id(label, i))
            got += 1
    return [(t, lab, tid) for t, (lab, tid) in seen.items() if t not in clash]


def labels() -> tuple[str, ...]:
    """The labels the templates cover, in table order."""
    return tuple(TEMPLATES)


def holdout_ids(share: float, seed: int) -> set[str]:
    """A ``share`` of each label's template ids (at least one per label), chosen by ``seed``."""
    rng = random.Random(seed)
    by: dict[str, list[str]] = {}
    for label, i, _, _ in templates():
        by.setdefault(label, []).append(template_id(label, i))
    out: set[str] = set()
    for ids in by.values():
        out |= set(rng.sample(ids, max(1, round(share * len(ids)))))
    return out


def training_corpora(n: int = 60000, seed: int = 2026,
                     holdout: float = 0.15) -> dict[str, list[tuple[str, str, str]]]:
    """Every corpus ``tools/train_clause_model.py`` uses with these settings: ``split`` (the
    templates not held out, ``n`` clauses), ``held_out`` (the held-out templates, ``n // 8``
    clauses with another seed, none also in ``split``) and ``full`` (every template, ``n``
    clauses: what the shipped model is fitted on)."""
    held = holdout_ids(holdout, seed)
    split = generate(n, seed, keep=lambda tid: tid not in held)
    seen = {t for t, _, _ in split}
    test = [r for r in generate(n // 8, seed + 1, keep=lambda tid: tid in held) if r[0] not in seen]
    return {"split": split, "held_out": test, "full": generate(n, seed)}
