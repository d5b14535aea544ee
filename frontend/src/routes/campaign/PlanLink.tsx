/** A campaign's plan, linked: its name and version as the campaign answer states them. */

import { Link } from "react-router";
import type { Schemas } from "../../api/client";

export function PlanLink({ campaign: c }: { campaign: Schemas["CampaignOut"] }) {
  return (
    <Link to={`/plans/${c.plan_id}`}>
      {c.plan_name || `#${c.plan_id}`}
      {c.plan_version ? ` v${c.plan_version}` : ""}
    </Link>
  );
}
